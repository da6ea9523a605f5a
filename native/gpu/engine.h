// The progressive radiosity loop on the GPU (paper 2-3): state, buffers and one step.
// Lives on the solver's worker thread, whose EGL context must be current.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <set>
#include <vector>

#include "atlas/cluster_frame.h"
#include "atlas/clusters.h"
#include "atlas/elements.h"
#include "core/memory_estimate.h"
#include "core/result.h"
#include "core/scene.h"
#include "core/settings.h"
#include "gpu/emitters.h"
#include "gpu/gather_programs.h"
#include "gpu/gl_handles.h"
#include "gpu/phase_timers.h"
#include "gpu/shooters.h"
#include "gpu/shot_cache.h"
#include "gpu/shot_view.h"
#include "gpu/subdivision.h"
#include "gpu/visibility_pass.h"

namespace rb::gpu {

struct Selection {
    glm::vec4 total{0.0f};       // unshot power of all triangles: rgb, luminance
    double cone_unshot = 0.0;    // Engine::m_cone_unshot when the total was reduced (it holds that)
    int best = -1;               // triangle of highest residual power
    glm::vec4 best_power{0.0f};  // of the best triangle, or of the best cluster when clustered
    int cluster = -1;             // cluster of highest residual power (clusters on), best = its brightest triangle
    float cluster_tri_power = 0.0f;  // luminance of that triangle's residual power
    // (when clustered, `cluster` is a parent of ClusterSet::parents: its children shoot)
};

struct ElementShot {           // what the gather of an element shot needs beside its map
    glm::vec3 radiosity{0.0f};   // unshot radiosity of the shooter element, W/m²
    bool deferred = false;       // form factors stored for the normalisation (shot_apply.comp)
    bool coarse = true;          // reflected light: the receiver hierarchy may serve it
    // A cluster shot: one disc for many triangles, normalised to its map's coverage, so that
    // coverage sets its whole energy: the full-resolution map (the half-resolution one of
    // reflected light cost the demo room's clustered balance 0.984 -> 0.980).
    bool full_map = false;
    glm::vec3 normal{0.0f};      // shooter element normal and area
    float area = 0.0f;
    int skip_cluster = -1;       // a cluster shot's own members receive nothing
    float polygon_range = 0.0f;  // squared distance / area below which the near field's form factor
    std::vector<glm::vec3> block_poly;  // outline, offsets from poly_origin; empty: the disc term only
    glm::vec3 poly_origin{0.0f};  // the block's centre (or, gpu_view, the outline's centroid)
    float poly_scale = 1.0f;     // element area / outline area
    float poly_area = 0.0f;      // gpu_view: the outline's area (the GPU divides its element area by it)
    // A cluster shot's near field: its sub-discs (binding 29, cluster_bins.comp) instead of
    // the outline; their norm (spread area / power) is the ShotView's, written on the GPU.
    bool sub_discs = false;
    bool probe = false;  // the emitter probe's counting pass (Engine::emitter_casts_shadows)
    // An emission profile: each receiver's share times a mask of the direction from the
    // shooter to it. 1: a spot lamp's sphere (Mesh::spot_masked), the cone about mask_axis
    // (mask_shape as spot_shape: cos half angle, width, cosine); 2: an area lamp's Spread
    // (Mesh::spread), mask_shape = (tan a, 1 / (tan a - a), 0) about the shooter's normal.
    int mask = 0;
    glm::vec3 mask_axis{0.0f, 0.0f, -1.0f}, mask_shape{0.0f};
    // Its ShotView (origin, frame, normal, area, radiosity and, for a cluster, sub_norm) is
    // already on the GPU (shot_view.comp wrote it): the fields above that it holds are not
    // uploaded.
    bool gpu_view = false;
};

class Engine {
public:
    // limits: what the device lets the bake use (core/memory_estimate.h): the bake is refused
    // before allocating when its estimate is above them.
    Engine(const Scene& scene, const Settings& settings, const MemoryLimits& limits = {});
    ~Engine();

    bool has_work() const;       // something left with non-zero unshot power
    void iterate();              // shoot one emitter or one triangle (all its elements)
    double convergence() const;  // 1 - unshot / emitted
    // convergence() has reached the target, and no region is estimated further off than the
    // target allows (engine_regions.cpp); may raise the shot target and say no.
    bool converged();
    // convergence() plus what the shots since the last reduction removed, estimated (Solver's
    // Progress::convergence_shown): each shot's power as ranked times the share of it that the
    // last batch's shots took off the unshot total (1 - rho before any batch is measured).
    double shown_convergence() const;
    int iterations() const { return m_iterations; }
    std::pair<int, int> last_shooter() const { return m_last_shooter; }  // (mesh, tri) or (-1, light)
    const Stats& stats() const { return m_stats; }
    Result finish();             // post-process (paper 3.1) and read back
    // The solve is over: frees what only iterations use (coarse receivers, clusters, shot
    // factors), so that the final read-back's Result does not add to the solve's peak.
    // finish() still works; iterate() must not be called again.
    void release_solve_buffers();
    // Deletes buffers and makes the driver let go of their storage now
    // (shaders/release_bindings.comp).
    void release(std::initializer_list<Buffer*> buffers);
    // Called after each visibility map and gather of an iteration with (done, total): one
    // iteration shoots many blocks and can take seconds on a large scene, so progress must
    // move within it (issue 10). On the engine's thread.
    void set_shot_callback(std::function<void(int, int)> f) { m_on_shot = std::move(f); }

private:
    // After a rebuild (subdivision): residual and upload_solve_buffers. The first build
    // streams elements and residual instead (the constructor).
    void upload(std::vector<glm::vec4> residual, const std::vector<glm::vec4>& irradiance);
    // Its triangle's emission: an element's radiosity is that plus rho times its irradiance
    // (the solve keeps no radiosity buffer).
    const glm::vec3& emission_of(const GpuElem& el) const;
    // The triangles and every per-element buffer but elements and residual, for
    // m_elem_count elements. irradiance empty: (0, 0, 0, 1) everywhere, cleared on the GPU.
    void upload_solve_buffers(const std::vector<glm::vec4>& irradiance);
    // After a rebuild: the elements go to the GPU and their CPU copy is freed (the solve
    // reads the GPU's), before the clusters and coarse receivers are built. What reads
    // elements after this reads them back (buffer_io.h).
    void record_atlas_stats();
    void upload_elements();
    std::vector<std::vector<int>> tile_sizes() const;
    void check_extent() const;                 // core/limits.h: throws InputError
    void check_finite(const char* when) const;  // the selection's unshot power: throws InputError
    float far_distance() const;  // beyond any two points of the scene: the depth range
    double sky_share(const Scene& scene, double total_area) const;  // the sky's share of the light
    std::vector<VisibilityView> emitter_views(const Emitter& e) const;
    // light_shot: the views are a lamp's or the sun's (their maps are drawn so).
    void maybe_subdivide(const std::vector<VisibilityView>& views, bool light_shot);
    // Shadow edges of a shooter with less than k_refine_share of all the light cannot show
    // beside the rest: its detection would refine, for nothing, receivers that brighter light
    // may never shadow (three emitter pairs 1e6 : 1 : 1e-6 apart: the dimmest one's view saw
    // the others' receivers half hidden and refined them).
    static constexpr double k_refine_share = 1e-4;
    static bool refines_for(double shooter_power, double all_light) {
        return shooter_power >= k_refine_share * all_light;
    }
    bool area_light_triangle(TriangleRef r) const;  // emits, in an area light (m_area_light)
    // Lamps', suns' and area lights' shadow boundaries, before the atlas is made
    // (engine_direct_refinement.cpp): raises m_levels; true if any level rose.
    bool refine_for_direct_light(const AtlasLayout& base_layout);
    // False (nothing changed) when the refined atlas would not fit the memory limits.
    bool rebuild_atlas();
    size_t partial_count(size_t receivers) const;  // workgroups of shot_sum over these receivers
    // The deferred shot just gathered: scaled to its map's covered hemisphere when
    // `normalise`, applied, and its row written to `row` when that is not 0 (the shot cache).
    // The shot's radiosity and area are the ShotView's (uniform block 0). cluster >= 0: a
    // cluster shot, which shot_scale.comp may undo (its point inside an object).
    void normalise_and_apply(bool normalise, GLuint row, int cluster = -1);
    void shot_scale(int cluster);  // binding 22: scale, back-face share
    void replay_shot(const ShooterElement& s, GLuint row);  // a stored row times s's radiosity
    void apply_shot(GLuint factors, bool coarse, bool normalised, GLuint row);
    void reset_shot_cache();  // after every (re)build of the element set
    size_t shoot_blocks(int tri) const;  // blocks of its tile at its shoot level (occupied or not)
    size_t shooter_block_count() const;  // of every triangle: an upper bound on the blocks that shoot
    void seed_capture();  // the clusters' ray-cast prior (atlas/cluster_probe.h), before any shot
    std::vector<float> m_cluster_capture;  // per cluster, from the probe
    std::vector<int> m_sight_first;         // the probe's sight (atlas/cluster_probe.h)
    std::vector<glm::ivec2> m_sight;
    int m_sight_rays = 0;
    // engine_regions.cpp: the region check at the shot target (core/region_error.h).
    std::vector<bool> m_cluster_emits;      // per cluster: an emissive triangle (alone)
    Buffer m_regions;                       // 2 vec4 per cluster (shaders/region_sums.comp)
    Program m_region_sums;
    double m_shot_target = 0.0;             // the target convergence, raised by the region check
    void build_region_buffers();
    std::vector<RegionError> regions_now(std::vector<RegionSums> sums) const;
    double region_error_now();              // from the GPU's sums
    double final_region_error(const std::vector<RegionSums>& sums);  // finish(): fills Stats::regions
    int m_region_raises = 0, m_region_checked_at = -1;
    bool m_region_passed = false;
    std::vector<ClusterFrame> m_cluster_frames;  // per cluster: its near field's bins (atlas/cluster_frame.h)
    Buffer m_sub_discs;
    void select();
    void select_clusters();           // engine_clusters.cpp: cluster sums and arg-max
    void build_cluster_buffers();     // after every (re)build of the element set
    bool shoot_whole_cluster() const; // the selected cluster shoots as one element
    bool whole_cluster(int parent, float tri_power, float power) const;
    void queue_clusters(GLuint power_of, GLuint best_of);
    void queue_triangles();
    double unshot_to_target() const;  // luminance of the unshot power above what the target leaves
    double unshot_power() const;      // luminance-weighted, emitters included
    glm::dvec3 unshot_triangle_power() const;  // rgb, spot spheres' out-of-cone share left out
    std::vector<std::vector<double>> m_cone_loss;  // per mesh and triangle, until it first shoots (cone_losses)
    double m_cone_unshot = 0.0;       // their sum
    bool m_batch_select = false;  // Settings::batched_selection as planned
    bool take_queued();
    void shoot_cluster(int cluster);  // one cluster from one map (no progress report)
    void shoot_parent(int parent);    // every child of a parent cluster, one map each
    // A parent has children of its own (cluster_splits split one): select over parents.
    bool clusters_split() const { return m_clusters.parents.size() != m_clusters.ranges.size(); }
    void build_receiver_buffers();    // engine_receivers.cpp: the coarse receivers of the hierarchy
    void gather_receivers(int skip_tri, const ElementShot* shot);  // after a map
    void run_cull(const Program& cull, const Buffer& list, int skip_tri, const ElementShot& shot,
                  size_t invocations);  // engine_receivers.cpp
    void list_reachable_by_blocks(int skip_tri, const ElementShot& shot);
    // An emissive triangle's blocks without an emission profile: one list of the elements any
    // of them can reach, made by the first block's gather_fine_list (receiver_cull.comp ANY_BLOCK).
    void share_block_list(int tri, const std::vector<LevelledShooter>& blocks);
    bool m_share_list = false, m_list_shared = false;
    void list_reachable_any(int skip_tri, const ElementShot& shot);
    Buffer m_block_planes;  // vec4 centre + area, vec4 normal per block
    size_t m_block_planes_count = 0;
    Program m_receiver_cull_any;
    // Reflected light at the coarse receivers is summed over shots (coarse_acc, binding 2) and
    // handed to the fine elements (coarse_flush.comp) only where they are read: every coarse
    // receiver before a read-back or a refinement, a shooter's own before its build (selection
    // counts what they hold without handing it on: select_triangles.comp held_power).
    void flush_coarse(bool timed);  // timed: in a phase of its own (not inside another)
    void flush_coarse_of(int tri, int cluster);  // one triangle's, or (cluster >= 0) a cluster's members'
    void bind_flush_buffers();
    bool m_coarse_pending = false;  // coarse_acc holds light not yet applied
    void dispatch_list(const Program& program, int local);  // over the GPU-built list (binding 17)
    void clear_list(const Buffer& list);  // and binds it at 17
    void shoot_emitter(const Emitter& e);
    void shoot_triangle(int tri, bool coarser);  // coarser: a re-shot one level up (Settings::coarse_reshots)
    // A triangle whose tile is one block at its shoot level, shot without a read-back: its
    // shooter's view written on the GPU (shot_view.comp), as a cluster shot's.
    void shoot_one_block(int tri, int level);
    void dispatch_shooter_build(int tri, int level, int blocks);  // shooter_build.comp into m_shooters
    // shot_view.comp: the ShotView from m_shooters (a cluster's, or with -1 a triangle's one
    // block), with the barrier that lets the map, cull and gather read it.
    void write_view_on_gpu(int cluster);
    // The shot's near-field outline (block_polygon's vertices, offsets from `origin`, null:
    // from the outline's centroid) and emission profile (a spot's cone, an area lamp's
    // Spread) for a block of triangle tri.
    void set_block_shape(ElementShot& shot, int tri, glm::ivec2 block_texel, int level, const glm::dvec3* origin);
    void set_emission_profile(ElementShot& shot, int tri) const;
    // Squared distance / block area within which a block's receivers take its outline's form factor.
    float block_polygon_range() const;
    std::vector<ShooterElement> build_shooters(int tri, int level);
    int usual_shoot_level(int tri) const;  // mip level without emitter blocks
    int shoot_level_of(int tri) const;  // mip level this triangle shoots from
    void list_reachable(int skip_tri, const ElementShot& shot, size_t count, bool fine,
                        const Buffer& list);
    // A deferred coarse shot's last pass over only what it reached (listed_apply.comp).
    void apply_listed(bool normalised);
    void gather_fine_list(int skip_tri, const ElementShot& shot);
    void set_shot_uniforms(const Program& p, const ElementShot& shot);  // gather.comp, receiver_cull.comp
    // The ShotView of a shot the CPU knows (lamps, the sun, blocks, probes; null shot: a light).
    void write_shot_view(const VisibilityView& view, const ElementShot* shot);
    // A GPU-to-CPU read while solving waits until the GPU has done what was issued: counted
    // once per wait (Stats::readbacks), not per read (reads right after one find it idle).
    void note_readback() { ++m_stats.readbacks; }
    // The GPU's count of cluster shots moved off a buried point (shot_scale.comp) into
    // Stats::buried_cluster_points; before the flags are rebuilt or freed.
    void take_buried_count();
    size_t m_buried_before = 0;
    bool emitter_casts_shadows(int tri);  // probe from its centre: is any receiver occluded?
    void gather_common(const VisibilityView& view, int skip_tri, const ElementShot* shot = nullptr);
    double arrived_power();
    void begin_shots(int total);
    void shot_done();
    double remaining_error(double capture, double lit_area, double lit_radiosity, double lit_rho) const;
    glm::dvec3 ambient(double capture = 1.0) const;  // eqs. 4-6 (capture: Stats::capture)

    const Scene& m_scene;
    Settings m_settings;
    MemoryLimits m_limits;
    bool m_normalise = false;  // the planner's shot_normalisation decision
    AtlasLayout m_layout;
    ElementSet m_set;
    size_t m_elem_count = 0;  // m_set.elems is emptied once uploaded
    double m_refined_growth = 0.0;  // elements added by refinement at shadow boundaries, a share (the report's cost)
    std::vector<Emitter> m_emitters;
    size_t m_next_emitter = 0;
    double m_emitter_unshot = 0.0;
    double m_emitted = 0.0;
    // Power arrived on the surfaces once every lamp has shot (-1: not yet): what arrives
    // after it came from surfaces, whose share of their shot power that is measures how much
    // of the unshot power can still arrive (Stats::estimated_error in open scenes).
    double m_lamp_arrived = -1.0;
    Selection m_selection;
    // shown_convergence(): power shot since the last reduction (as ranked), the unshot total
    // that reduction found, and the measured share of shot power that leaves the total
    // (-1 until measured); a lamp or sun shot in between makes the interval unusable.
    double m_batch_shot = 0.0, m_reduced_unshot = 0.0, m_batch_rate = -1.0;
    bool m_batch_clean = false;
    void note_reduction();
    // Whole-cluster shots the last reduction ranked next (queue_clusters): shot before the
    // next reduction, so its pass over every element and its read-back serve several shots.
    std::deque<Selection> m_queued;
    int m_iterations = 0;
    std::pair<int, int> m_last_shooter{-1, -1};
    Stats m_stats;
    std::function<void(int, int)> m_on_shot;
    int m_shots_done = 0, m_shots_total = 0;
    glm::dvec3 m_bounds_min{0.0}, m_bounds_max{0.0};
    glm::dvec3 m_reflectance_avg{0.0};  // area-weighted, for the interreflection factor (eq. 6)

    Buffer m_tris, m_elems, m_residual, m_irradiance, m_tri_power, m_selection_buf, m_shooters;
    Buffer m_shot_ff, m_partials;
    Program m_select_tris, m_select_tris_thread, m_select_max, m_shooter_build, m_shot_sum, m_shot_apply;
    // gather.comp's programs: an element shot's (pass over fine elements or coarse receivers),
    // null: a lamp's or the sun's.
    GatherPrograms m_gathers;
    const Program& gather_program(const ElementShot* shot, bool coarse_pass = false);
    void set_gather_uniforms(const Program& gather, const VisibilityView& view, int skip_tri,
                             const ElementShot* shot, const VisibilityPass& pass);
    bool m_use_cache = false;  // the planner's shot_cache decision
    ShotCache m_cache;
    std::vector<char> m_tri_cached;  // per triangle: every block of its last full-level shot is stored
    std::unique_ptr<VisibilityPass> m_visibility;  // direct light: lamps, emissive triangles
    // Reflected light (Settings::reflected_resolution); null where it is the same edge.
    std::unique_ptr<VisibilityPass> m_reflected_visibility;
    Buffer m_map_lists;                   // map_split.comp's draw lists (m_occluders.lists)
    OccluderRuns m_occluders;             // what the visibility maps draw (calculation surfaces not)
    std::vector<bool> occluding_triangles() const;
    VisibilityPass* m_last_pass = nullptr;  // the map of the last gather (normalisation reads it)
    std::unique_ptr<VisibilityPass> m_sun_visibility;  // sun_pass(): while a parallel light shoots
    VisibilityPass& sun_pass();
    static constexpr int k_max_sun_resolution = 4096;  // 84 MB of depth + coverage at most
    bool m_use_clusters = false;  // the planner's shooter_clusters decision
    ClusterSet m_clusters;
    Buffer m_cluster_tris, m_cluster_ranges, m_cluster_power, m_cluster_best, m_tri_cluster;
    Buffer m_parent_ranges, m_parent_power, m_parent_best;  // parent_sum.comp
    void upload_cluster_ranges();  // m_cluster_ranges with .z, .w into m_cluster_runs, and the runs
    Buffer m_cluster_runs;  // ivec2 first element, count: each cluster's elements (.z, .w of its range)
    Program m_cluster_sum, m_cluster_build, m_cluster_bins, m_parent_sum;
    bool m_use_hierarchy = false;  // the planner's receiver_hierarchy decision
    size_t m_coarse_count = 0;
    Buffer m_coarse, m_coarse_of, m_coarse_ff, m_near_list, m_near_args, m_coarse_members, m_coarse_ranges;
    Buffer m_coarse_list;  // the coarse receivers a coarse shot reached (kept for apply_listed)
    Buffer m_coarse_acc;   // vec4 per coarse receiver: light not yet applied (flush_coarse)
    Buffer m_coarse_radius;  // float per coarse receiver: CoarseReceivers::radius
    Program m_receiver_cull_blocks;  // receiver_cull.comp BY_COARSE (gather_fine_list)
    // receiver_cull.comp's plain lists: [coarse receivers][with an emission profile].
    Program m_receiver_culls[2][2];
    Program m_list_args, m_coarse_near, m_shot_sum_coarse, m_shot_scale;
    Program m_release_bindings, m_listed_apply, m_view_writer, m_cluster_zero, m_coarse_flush;
    Program m_listed_to_acc, m_coarse_flush_tris;  // listed_apply.comp COARSE_TO_ACC, coarse_flush.comp BY_TRIANGLES
    Buffer m_tri_coarse;  // int per triangle + 1: its first coarse receiver (theirs are contiguous)
    Buffer m_shot_view;      // ShotView, uniform block 0 (gpu/shot_view.h)
    Buffer m_cluster_flags;  // undo, buried count, pad, then per cluster: moved to its brightest member
    bool m_last_shot_coarse = false;  // the last deferred gather left coarse_ff + the near list
    Buffer m_shot_scale_buf, m_probe;
    Buffer m_tri_edges;  // ivec4 per triangle: occluder_edges, for the lamp and sun ray test
    Buffer m_capture;  // float per triangle: share of its reflected light that lands (1 until shot)
    PhaseTimers m_timers;
    LdtTextures m_ldts;
    std::vector<std::vector<int>> m_base_sizes, m_levels;  // tile edge before refinement, level
    std::set<std::pair<int, int>> m_capped;  // refinement stopped by Settings::refine_max_tile
    void drop_capped(std::vector<TriangleRef>& flagged);
    // Ranked power of a triangle's first shot, 0 until it shoots: refinement and the emitter
    // probe happen before the first shot, re-shots may go coarser (Settings::coarse_reshots).
    std::vector<std::vector<float>> m_first_shot;
    std::vector<std::vector<float>> m_emitter_blocks;      // blocks an emissive triangle wants (0: none)
    std::vector<bool> m_area_light;  // per mesh: it emits from at most k_area_light_share of the scene
    std::unique_ptr<ShadowBoundaryDetector> m_detector;
    Texture m_dummy_ldt;
};

}  // namespace rb::gpu
