#include "gpu/engine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "atlas/occluder_edges.h"
#include "atlas/texel_sizes.h"
#include "atlas/tile_polygon.h"
#include "core/errors.h"
#include "core/result_edges.h"
#include "core/free_memory.h"
#include "core/limits.h"
#include "core/luminance.h"
#include "core/planner.h"
#include "gpu/preprocess_pass.h"
#include "gpu/buffer_io.h"
#include "gpu/selection_batch.h"
#include "gpu/shader_library.h"
#include "photometry/photometry.h"

namespace rb::gpu {
namespace {

constexpr int k_mode_element = 0, k_mode_point = 1, k_mode_directional = 2;
// Receivers closer to a shooter block than sqrt(k * block area) get the exact polygon form
// factor (gather.comp), the rest the disc approximation (eq. 2). FormFactor::Disc: k = 8, the
// near field only. FormFactor::Polygon: k = 1e4 (100 block sizes), where the disc term is
// within ~1e-4 of the polygon, while the contour integral in float32 loses digits to
// cancellation as d²/A grows (a 1 mm emitter 1 m away, d²/A = 1e7: +0.1% RMS; 1e8: 44%).
constexpr float k_near_block = 8.0f;
// A shot point whose map shows back faces over more than this cosine-weighted share lies
// inside a closed object (shot_scale.comp, for cluster shots).
constexpr float k_buried_share = 0.5f;
constexpr float k_polygon_range = 1e4f;
// Mean elements per triangle up to which selection sums each triangle in one invocation
// (select_triangles.comp THREAD_PER_TRIANGLE) rather than one workgroup (tile 16 has ~150).
constexpr int k_thread_select_elements = 160;


// Settings::emitter_blocks spread over one mesh's emissive triangles by area: how many
// shooter blocks each should be split into (0 for triangles that emit nothing). Only for
// area lights, meshes whose emitting area is at most k_area_light_share of the scene's:
// where most of the scene emits (a furnace, a glowing wall) there is no lamp penumbra to
// resolve, while splitting every surface into fine blocks would multiply the shots of
// every iteration.
constexpr double k_area_light_share = 0.1;

}  // namespace

// The most the uniform sky can add, as a share of all light: π L over every surface (each
// receives at most π L) against the other emitters' power (a sun's bound, as above) and the
// emissive triangles'. -1 without a sky. Below what the target convergence leaves unshot
// it cannot show in the result (the default world of a new Blender scene, 0.05 W/m²/sr,
// beside a room's lamps), and its directions' maps and gathers are skipped.
double Engine::sky_share(const Scene& scene, double total_area) const {
    if (!scene.has_sky()) return -1.0;
    const double sky = 3.14159265358979 * luminance(scene.sky.radiance) * total_area;
    double other = 0.0;
    for (const auto& e : m_emitters)
        if (!e.sky) other += e.power;
    for (const auto& m : scene.meshes)
        for (size_t t = 0; t < m.triangle_count() && t < m.emission.size(); ++t)
            if (emits(m.emission[t])) other += luminance(m.emission[t]) * m.triangle_area(t);
    return sky + other > 0.0 ? sky / (sky + other) : 1.0;
}

namespace {

double emitting_area(const Mesh& m) {
    double total = 0.0;
    for (size_t t = 0; t < m.triangle_count() && t < m.emission.size(); ++t)
        if (emits(m.emission[t])) total += m.triangle_area(t);
    return total;
}

bool is_area_light(const Mesh& m, double scene_area) {
    const double total = emitting_area(m);
    return total > 0.0 && total <= k_area_light_share * scene_area;
}

std::vector<float> emitter_block_shares(const Mesh& m, int blocks, double scene_area) {
    std::vector<float> area(m.triangle_count(), 0.0f);
    if (blocks <= 0 || !is_area_light(m, scene_area)) return area;
    const double total = emitting_area(m);
    for (size_t t = 0; t < m.triangle_count() && t < m.emission.size(); ++t)
        if (emits(m.emission[t])) area[t] = float(blocks * (m.triangle_area(t) / total));
    return area;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string mesh_label(const Scene& scene, size_t m) {
    const std::string& name = scene.meshes[m].name;
    return "mesh " + (name.empty() ? std::to_string(m) : "'" + name + "'");
}

// The input's losses a user should hear of (Stats::warnings).
std::vector<std::string> input_warnings(const Scene& scene, const AtlasLayout& layout, const ElementSet& set) {
    std::vector<std::string> out;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const size_t skipped = layout.skipped_in_mesh[m], far = layout.skipped_far[m];
        const std::string of = " of " + std::to_string(scene.meshes[m].triangle_count()) + " triangles";
        if (far > 0)
            out.push_back(mesh_label(scene, m) + ": " + std::to_string(far) + of +
                          " skipped: too small for float32 to resolve at their distance from the origin "
                          "(10^4 times their size or more); move the scene nearer the origin");
        if (skipped > far)
            out.push_back(mesh_label(scene, m) + ": " + std::to_string(skipped - far) + of +
                          " skipped: zero area, not finite, or slivers thinner than 1e-6 of their length");
        if (set.duplicates[m] > 0)
            out.push_back(mesh_label(scene, m) + ": " + std::to_string(set.duplicates[m]) + of +
                          " duplicate triangles of " +
                          (size_t(set.duplicate_of_mesh[m]) == m ? std::string("the same mesh")
                                                                 : mesh_label(scene, size_t(set.duplicate_of_mesh[m]))) +
                          " in place (same vertices, same side): they show the light there but add none "
                          "(no emission, reflection or shadow of their own)");
        if (set.clamped_reflectance[m] > 0)
            out.push_back(mesh_label(scene, m) + ": reflectance x albedo texture above 1 at " +
                          std::to_string(set.clamped_reflectance[m]) +
                          " elements, clamped to 1 (a surface cannot reflect more light than it receives)");
    }
    return out;
}

}  // namespace

Engine::Engine(const Scene& scene, const Settings& settings, const MemoryLimits& limits)
    : m_scene(scene), m_settings(settings), m_limits(limits) {
    auto t0 = std::chrono::steady_clock::now();
    m_settings.validate();
    m_shot_target = m_stats.shot_target = m_settings.target_convergence;
    m_base_sizes = density_tile_sizes(scene, m_settings);
    if (m_base_sizes.empty())
        for (const auto& m : scene.meshes) m_base_sizes.emplace_back(m.triangle_count(), m_settings.tile_size);
    double scene_area = 0.0;
    for (const auto& m : scene.meshes)
        if (!m.calculation_surface)  // not part of the scene's physics (core/scene.h)
            for (size_t t = 0; t < m.triangle_count(); ++t) scene_area += m.triangle_area(t);
    for (const auto& m : scene.meshes) {
        m_levels.emplace_back(m.triangle_count(), 0);
        m_first_shot.emplace_back(m.triangle_count(), 0.0f);
        m_emitter_blocks.push_back(emitter_block_shares(m, m_settings.emitter_blocks, scene_area));
        m_area_light.push_back(is_area_light(m, scene_area));
    }
    m_layout = layout_atlas(scene, m_settings, m_base_sizes);
    bool refined = false;
    if (m_settings.subdivision_levels > 0) {
        m_detector = std::make_unique<ShadowBoundaryDetector>(m_settings.visibility_resolution);
        refined = refine_for_direct_light(m_layout);
        if (!m_settings.subdivision_reflected) m_detector.reset();  // no later shot looks
    }
    {
        // Before the first large allocation: refuse what would not fit (issue 14); refinement
        // at shadow boundaries gives way first.
        MemoryEstimate est = estimate_memory(scene, m_settings, m_layout);
        if (refined) {
            const size_t unrefined = est.elements;
            AtlasLayout fine = layout_atlas(scene, m_settings, tile_sizes());
            const MemoryEstimate est_fine = estimate_memory(scene, m_settings, fine);
            try {
                check_memory(est_fine, m_limits, m_settings, "refining at shadow boundaries");
                m_layout = std::move(fine);
                est = est_fine;
                m_refined_growth = unrefined > 0 ? double(est.elements) / double(unrefined) - 1.0 : 0.0;
            } catch (const MemoryLimitError& e) {
                m_stats.refinement_stopped = e.what();
                for (auto& lv : m_levels) std::fill(lv.begin(), lv.end(), 0);
                m_detector.reset();
            }
        }
        check_memory(est, m_limits, m_settings, "this bake");
        m_stats.memory_estimate_bytes = est.peak_bytes(m_limits.software);
        m_stats.memory_estimate_device_bytes = est.device_bytes;
    }
    m_set = order_triangles(scene, m_layout);
    // The elements stream to the GPU as they are made, so their CPU copy never exists whole
    // beside the GPU's (issue 10, memory). Initially B = ΔB = E (progressive radiosity starts
    // from the emitters' exitance).
    bool first = true;
    glm::dvec3 rho_area(0.0);
    ElementStream stream;
    stream.begin = [this](size_t total) {
        m_elem_count = total;
        const size_t n = std::max<size_t>(total, 1);
        m_elems = make_buffer(GLsizeiptr(n * sizeof(GpuElem)), nullptr);
        m_residual = make_buffer(GLsizeiptr(n * sizeof(glm::vec4)), nullptr);
    };
    stream.chunk = [&](size_t at, const std::vector<GpuElem>& elems, const std::vector<glm::vec4>& emission) {
        glNamedBufferSubData(m_elems.id(), GLintptr(at * sizeof(GpuElem)), GLsizeiptr(elems.size() * sizeof(GpuElem)),
                             elems.data());
        glNamedBufferSubData(m_residual.id(), GLintptr(at * sizeof(glm::vec4)),
                             GLsizeiptr(emission.size() * sizeof(glm::vec4)), emission.data());
        for (const auto& el : elems) {
            glm::dvec3 p(el.pos);
            m_bounds_min = first ? p : glm::min(m_bounds_min, p);
            m_bounds_max = first ? p : glm::max(m_bounds_max, p);
            first = false;
            if (!el.passive()) rho_area += glm::dvec3(el.rho) * double(el.area);
        }
    };
    build_elements(scene, m_layout, rasterize_occupancy(m_layout, raster_corners(m_set, m_layout)), m_set, &stream);
    check_gl("upload elements");
    m_stats.warnings = input_warnings(scene, m_layout, m_set);
    return_free_memory();  // the raster's and the texel lists' temporaries
    m_emitters = collect_emitters(scene, m_settings);

    for (const auto& e : m_emitters)
        if (e.kind == Emitter::Kind::Point) {
            m_bounds_min = glm::min(m_bounds_min, glm::dvec3(e.position));
            m_bounds_max = glm::max(m_bounds_max, glm::dvec3(e.position));
        }
    check_extent();
    if (m_set.total_area > 0.0) m_reflectance_avg = rho_area / m_set.total_area;
    // A parallel light's power is what reaches the scene; until it is shot, count the most it
    // can deliver (irradiance over the bounding sphere's cross-section) so that convergence
    // starts below 1 and the light is shot.
    const double radius = 0.5 * glm::length(m_bounds_max - m_bounds_min);
    for (auto& e : m_emitters)
        if (e.kind == Emitter::Kind::Directional) e.power = directional_power_bound(e, radius);
    // The planner decides what is simulated (the sky among it) before the power is counted.
    m_stats.effects = plan_effects(scene, m_settings, luminance(m_reflectance_avg),
                                   sky_share(scene, m_set.total_area), m_elem_count);
    if (!effect_on(m_stats.effects, "sky_light"))
        m_emitters.erase(std::remove_if(m_emitters.begin(), m_emitters.end(),
                                        [](const Emitter& e) { return e.sky; }),
                         m_emitters.end());
    for (const auto& e : m_emitters) m_emitter_unshot += e.power;
    m_emitted = m_emitter_unshot;
    if (m_emitters.empty()) m_lamp_arrived = 0.0;  // only emissive surfaces: all arrival is theirs

    m_select_tris = make_program({"select_triangles.comp"});
    m_select_tris_thread = make_program({"select_triangles.comp"}, "#define THREAD_PER_TRIANGLE 1\n");
    m_select_max = make_program({"select_max.comp"});
    m_shooter_build = make_program({"shooter_build.comp"});
    // The two every bake runs, here so that a shader error shows before the solve.
    m_gathers.init(float(m_settings.disc_weight));
    m_gathers.element(GatherPrograms::Pass::Fine, false, false);
    m_gathers.element(GatherPrograms::Pass::Coarse, false, false);
    m_shot_sum = make_program({"shot_sum.comp"});
    m_shot_apply = make_program({"shot_apply.comp"});
    m_cluster_sum = make_program({"cluster_sum.comp"});
    m_cluster_build = make_program({"cluster_build.comp"});
    m_cluster_bins = make_program({"cluster_bins.comp"});
    m_parent_sum = make_program({"parent_sum.comp"});
    m_list_args = make_program({"list_args.comp"});
    // RADBAKE_NO_SUBGROUPS=1: the shared-memory compaction even where subgroup ballots exist
    // (a diagnostic for a driver that gets them wrong; tests/python/test_receiver_hierarchy.py
    // compares the two).
    const char* no_subgroups = std::getenv("RADBAKE_NO_SUBGROUPS");
    std::string lists = no_subgroups && std::string(no_subgroups) == "1" ? "" : subgroup_list_defines();
    auto make_culls = [&] {
        for (int coarse = 0; coarse < 2; ++coarse)
            for (int profile = 0; profile < 2; ++profile)
                m_receiver_culls[coarse][profile] = make_program(
                    {"receiver_cull.comp"}, lists + (coarse ? "#define COARSE_RECEIVERS 1\n" : "") +
                                                (profile ? "#define PROFILE 1\n" : ""));
        m_receiver_cull_any = make_program({"receiver_cull.comp"}, lists + "#define ANY_BLOCK 1\n");
    };
    try {
        make_culls();
    } catch (const GpuError&) {
        if (lists.empty()) throw;
        lists.clear();  // a driver that names the extensions but does not compile them
        make_culls();
    }
    m_stats.subgroup_lists = !lists.empty();
    m_receiver_cull_blocks = make_program({"receiver_cull.comp"}, "#define BY_COARSE 1\n#define PROFILE 1\n");
    m_coarse_near = make_program({"coarse_near.comp"});
    m_shot_sum_coarse = make_program({"shot_sum_coarse.comp"});
    m_shot_scale = make_program({"shot_scale.comp"});
    m_release_bindings = make_program({"release_bindings.comp"});
    m_listed_apply = make_program({"listed_apply.comp"});
    m_coarse_flush = make_program({"coarse_flush.comp"});
    m_coarse_flush_tris = make_program({"coarse_flush.comp"}, "#define BY_TRIANGLES 1\n");
    m_listed_to_acc = make_program({"listed_apply.comp"}, "#define COARSE_TO_ACC 1\n");
    m_view_writer = make_program({"shot_view.comp"}, "#define SHOT_VIEW_WRITER 1\n");
    m_cluster_zero = make_program({"cluster_zero.comp"});
    m_region_sums = make_program({"region_sums.comp"});
    m_shot_view = make_shot_view_buffer();
    m_visibility = std::make_unique<VisibilityPass>(m_settings.visibility_resolution);
    if (m_settings.reflected_map_resolution() != m_settings.visibility_resolution)
        m_reflected_visibility = std::make_unique<VisibilityPass>(m_settings.reflected_map_resolution());
    m_dummy_ldt = make_texture_2d(GL_R32F, 1, 1);
    m_probe = make_buffer(GLsizeiptr(4 * sizeof(GLuint)), nullptr);

    m_normalise = effect_on(m_stats.effects, "shot_normalisation");
    m_use_clusters = effect_on(m_stats.effects, "shooter_clusters");
    m_use_hierarchy = effect_on(m_stats.effects, "receiver_hierarchy");
    m_batch_select = effect_on(m_stats.effects, "batched_selection");
    // Compiled in the setup, not in the first shot that runs them (the gather's timer).
    if (m_use_clusters) {
        m_gathers.element(GatherPrograms::Pass::Fine, true, false);
        m_gathers.element(GatherPrograms::Pass::Coarse, true, false);
    }
    if (effect_on(m_stats.effects, "emissive_meshes")) m_gathers.element(GatherPrograms::Pass::Fine, false, true);
    build_cluster_buffers();
    build_receiver_buffers();
    // After the coarse receivers: their build's temporaries never coexist with these.
    upload_solve_buffers({});
    {
        EffectDecision cache = plan_shot_cache(m_settings, m_elem_count, shooter_block_count());
        m_use_cache = cache.on;
        m_stats.effects.push_back(std::move(cache));
    }
    reset_shot_cache();
    // A spot's sphere sends only its cone's share of its Lambertian emission. Until a face
    // first shoots, its residual holds all of it, so the unshot total holds the rest too
    // (m_cone_unshot, before the first selection, which records it): without it the street's
    // four headlight spheres read as more unshot power than the whole scene emits, and its
    // progress said 0.0% shot until the disc lamp and several spheres had shot. Selection
    // still ranks a face by its whole power: ranked by its cone's share, the headlights
    // (5% of the street's power) were never shot before Fast's 90%.
    m_cone_loss.clear();
    m_cone_unshot = 0.0;
    for (const Mesh& m : m_scene.meshes) {
        m_cone_loss.push_back(m.spot_masked ? cone_losses(m) : std::vector<double>());
        for (const double l : m_cone_loss.back()) m_cone_unshot += l;
    }
    seed_capture();
    select();
    check_finite("before the first shot");
    m_emitted += luminance(glm::vec3(m_selection.total));  // the meshes' emitted power: nothing is shot yet
    m_emitted -= m_cone_unshot;
    record_atlas_stats();
    m_stats.units = m_settings.units == Units::Photometric ? "photometric" : "radiometric";
    m_stats.setup_s = seconds_since(t0);
}

Engine::~Engine() = default;

void Engine::upload(std::vector<glm::vec4> residual, const std::vector<glm::vec4>& irradiance) {
    m_elem_count = m_set.elems.size();
    // The residual's w is its element's area (as the first build's, build_elements): selection
    // reads one vec4 per element, not the element too (the street at Fast, 4.3 M elements: 105 -> 45 ms
    // a reduction, its solve 40.9 -> 36.8 s).
    for (size_t i = 0; i < residual.size() && i < m_set.elems.size(); ++i) residual[i].w = m_set.elems[i].area;
    m_residual = upload_vector(residual);
    upload_solve_buffers(irradiance);
}

void Engine::upload_solve_buffers(const std::vector<glm::vec4>& irradiance) {
    const size_t t = m_set.tris.size();
    m_tris = upload_vector(m_set.tris, 0);
    m_tri_edges = upload_vector(occluder_edges(m_set.tris), 0);
    m_occluders = occluder_runs(occluding_triangles());
    m_map_lists = make_buffer(GLsizeiptr(map_list_bytes(t)), nullptr);
    m_occluders.lists = m_map_lists.id();
    m_occluders.triangles = t;
    if (irradiance.empty()) {
        m_irradiance = make_buffer(GLsizeiptr(std::max<size_t>(m_elem_count, 1) * sizeof(glm::vec4)), nullptr);
        const glm::vec4 none(0.0f, 0.0f, 0.0f, 1.0f);
        glClearNamedBufferData(m_irradiance.id(), GL_RGBA32F, GL_RGBA, GL_FLOAT, &none);
    } else {
        m_irradiance = upload_vector(irradiance);
    }
    m_tri_power = make_buffer(GLsizeiptr(std::max<size_t>(t, 1) * sizeof(glm::vec4)), nullptr);
    m_capture = make_buffer(GLsizeiptr(std::max<size_t>(t, 1) * sizeof(float)), nullptr);
    const float whole = 1.0f;  // unknown until the triangle shoots: all of it may land
    glClearNamedBufferData(m_capture.id(), GL_R32F, GL_RED, GL_FLOAT, &whole);
    m_selection_buf = make_buffer(GLsizeiptr(3 * sizeof(glm::vec4)), nullptr);
    size_t blocks = 1;
    for (size_t i = 0; i < t; ++i) blocks = std::max(blocks, shoot_blocks(int(i)));
    blocks = std::max<size_t>(blocks, 2);  // a cluster shot's two points (cluster_build.comp)
    m_shooters = make_buffer(GLsizeiptr(blocks * sizeof(ShooterElement)), nullptr);
    m_shot_ff = make_buffer(GLsizeiptr(std::max<size_t>(m_elem_count, 1) * sizeof(float)), nullptr);
    m_partials = make_buffer(GLsizeiptr(partial_count(m_elem_count) * sizeof(glm::vec4)), nullptr);
    m_shot_scale_buf = make_buffer(GLsizeiptr(sizeof(glm::vec4)), nullptr);
    check_gl("upload scene buffers");
}

// Per global triangle: does it block light? All but the calculation surfaces' (core/scene.h).
std::vector<bool> Engine::occluding_triangles() const {
    std::vector<bool> occludes(m_set.tris.size());
    for (size_t g = 0; g < occludes.size(); ++g)
        occludes[g] = !m_set.passive[g];
    return occludes;
}

// Triangles, elements and texel sizes of the atlas in use: again after every refinement
// (the report's element count and texel range are the refined atlas's).
void Engine::record_atlas_stats() {
    m_stats.triangles = m_set.tri_refs.size();
    m_stats.skipped_triangles = m_layout.skipped;
    m_stats.elements = m_elem_count;
    const TexelSizes texels = texel_sizes(m_set, m_scene);
    m_stats.texel_min_m = texels.min;
    m_stats.texel_median_m = texels.median;
    m_stats.texel_max_m = texels.max;
}

void Engine::upload_elements() {
    m_elems = upload_vector(m_set.elems, 0);
    std::vector<GpuElem>().swap(m_set.elems);
    check_gl("upload elements");
}

void Engine::select() {
    const int t = int(m_set.tris.size());
    if (t == 0) {
        m_selection = {};
        return;
    }
    // The ranks count the light the coarse receivers hold for their elements (select_triangles.comp
    // held_power) without handing it on: at 198 k triangles that pass cost 40 ms a selection.
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, m_coarse_acc.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, m_tri_coarse.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, m_coarse.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m_tri_power.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, m_selection_buf.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 24, m_capture.id());
    m_queued.clear();
    ++m_stats.selections;
    m_timers.begin(Phase::Select);
    // Small tiles: one invocation per triangle; large ones: one workgroup per triangle.
    const bool per_thread = m_elem_count <= size_t(k_thread_select_elements) * size_t(t);
    const Program& sum = per_thread ? m_select_tris_thread : m_select_tris;
    glUseProgram(sum.id());
    set_uniform(sum, "u_tri_count", t);
    if (per_thread) {
        dispatch_1d(size_t(t), 64);
    } else {
        GLuint gx = GLuint(std::min(t, 65535)), gy = GLuint((t + int(gx) - 1) / int(gx));
        glDispatchCompute(gx, gy, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    const bool clustered = m_use_clusters && !m_clusters.ranges.empty();
    if (clustered) select_clusters();
    glUseProgram(m_select_max.id());
    set_uniform(m_select_max, "u_tri_count", clustered ? int(m_clusters.parents.size()) : t);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    m_timers.end();
    auto r = read_buffer<glm::vec4>(m_selection_buf.id(), 3);
    note_readback();  // the reads below find the GPU idle: no second wait
    m_selection.total = r[0];
    m_selection.cone_unshot = m_cone_unshot;
    m_selection.best = glm::floatBitsToInt(r[1].x);
    m_selection.best_power = r[2];
    m_selection.cluster = -1;
    if (clustered && m_selection.best >= 0) {
        glm::vec4 best;
        const GLuint best_of = clusters_split() ? m_parent_best.id() : m_cluster_best.id();
        glGetNamedBufferSubData(best_of, GLintptr(m_selection.best * sizeof(glm::vec4)), sizeof best, &best);
        m_selection.cluster = m_selection.best;
        m_selection.best = glm::floatBitsToInt(best.x);
        m_selection.cluster_tri_power = best.y;
        if (shoot_whole_cluster() && m_batch_select)
            queue_clusters(clusters_split() ? m_parent_power.id() : m_cluster_power.id(), best_of);
    } else if (m_selection.best >= 0 && m_batch_select) {
        queue_triangles();
    }
    m_timers.collect();  // the read-back above waited for the GPU: no stall
    note_reduction();
    check_gl("shooter selection");
}

void Engine::note_reduction() {
    const double u = unshot_power();
    if (m_batch_clean && m_batch_shot > 0.0) m_batch_rate = std::clamp((m_reduced_unshot - u) / m_batch_shot, 0.0, 1.0);
    m_reduced_unshot = u;
    m_batch_shot = 0.0;
    m_batch_clean = true;
}

double Engine::shown_convergence() const {
    if (m_emitted <= 0.0) return 1.0;
    const double rate = m_batch_rate >= 0.0 ? m_batch_rate : std::clamp(1.0 - luminance(m_reflectance_avg), 0.0, 1.0);
    // 0.9: a batch's later shots remove less than its first (their ranks were lower), and
    // the bar should rather lag than run ahead and stand still.
    const double u = std::max(0.0, unshot_power() - 0.9 * rate * m_batch_shot);
    return std::clamp(1.0 - u / m_emitted, convergence(), 1.0);
}

// Batched selection (gpu/selection_batch.h) of triangles, where each reduction is a pass over
// millions of elements: the street at 32 texels/m, 4.3 M elements, 0.1 s per reduction.
void Engine::queue_triangles() {
    std::vector<glm::vec4> power(m_set.tris.size());
    glGetNamedBufferSubData(m_tri_power.id(), 0, GLsizeiptr(power.size() * sizeof(glm::vec4)), power.data());
    for (const int t : batch_after(power, m_selection.best, m_selection.best_power.w, [](int) { return true; },
                                   unshot_to_target())) {
        Selection q = m_selection;
        q.best = t;
        q.best_power = power[size_t(t)];
        m_queued.push_back(q);
    }
}

// A parallel light's orthographic map spans the whole scene, so at the hemisphere maps'
// resolution one of its texels can be many elements wide (a 40 m open scene at 512: 11 cm
// against 4-8 cm texels), and the outline of every sun patch through a window moves by it
// (+5.5% mean irradiance on a house's floor). Its texel follows the elements' size instead:
// the sun is shot once, so the larger map costs one render.
VisibilityPass& Engine::sun_pass() {
    if (!m_sun_visibility) {
        const double element = m_elem_count > 0 ? std::sqrt(m_set.total_area / double(m_elem_count)) : 1.0;
        const double wanted = double(far_distance()) / std::max(element, 1e-9);
        int res = m_settings.visibility_resolution;
        while (res < k_max_sun_resolution && double(res) < wanted) res *= 2;
        m_sun_visibility = std::make_unique<VisibilityPass>(res);
        m_stats.sun_map_resolution = res;
    }
    return *m_sun_visibility;
}

bool Engine::has_work() const {
    return m_next_emitter < m_emitters.size() || (m_selection.best >= 0 && m_selection.best_power.w > 0.0f);
}

// The triangles' unshot power (rgb; .w of the total is the capture-weighted rank sum), less
// what unshot spot spheres hold outside their cones, in proportion. Within a batch the total
// is the reduction's: so is the cone share it holds.
glm::dvec3 Engine::unshot_triangle_power() const {
    const glm::dvec3 total(m_selection.total);
    const double held = luminance(total);
    return held > 0.0 ? total * (std::max(0.0, held - m_selection.cone_unshot) / held) : glm::dvec3(0.0);
}

// All unshot power, wherever it would go.
double Engine::unshot_power() const { return luminance(unshot_triangle_power()) + m_emitter_unshot; }

double Engine::unshot_to_target() const {
    if (m_emitted <= 0.0) return 0.0;
    return std::max(0.0, unshot_power() - (1.0 - m_shot_target) * m_emitted);
}

double Engine::convergence() const {
    if (m_emitted <= 0.0) return 1.0;
    return std::clamp(1.0 - unshot_power() / m_emitted, 0.0, 1.0);
}

bool Engine::area_light_triangle(TriangleRef r) const {
    const auto& em = m_scene.meshes[size_t(r.mesh)].emission;
    return m_area_light[size_t(r.mesh)] && size_t(r.triangle) < em.size() && emits(em[size_t(r.triangle)]);
}

void Engine::iterate() {
    if (m_next_emitter < m_emitters.size()) {
        m_queued.clear();  // ranked before this emitter's light arrived
        const Emitter& e = m_emitters[m_next_emitter++];
        m_emitter_unshot = std::max(0.0, m_emitter_unshot - e.power);
        m_batch_clean = false;  // exact in the total already: not a triangle's ranked power
        m_last_shooter = {-1, int(m_next_emitter) - 1};
        if (e.kind == Emitter::Kind::Directional) {
            double before = arrived_power();
            shoot_emitter(e);
            m_sun_visibility.reset();  // its map is large; another sun makes its own
            const double after = arrived_power();
            m_emitted += after - before - e.power;  // replace the bound by what arrived
            if (m_next_emitter == m_emitters.size()) m_lamp_arrived = after;
        } else {
            shoot_emitter(e);
            if (m_next_emitter == m_emitters.size()) m_lamp_arrived = arrived_power();
        }
    } else if (shoot_whole_cluster()) {
        const TriangleRef ref = m_set.tri_refs[m_selection.best];
        m_last_shooter = {ref.mesh, ref.triangle};
        m_batch_shot += luminance(glm::vec3(m_selection.best_power));
        shoot_parent(m_selection.cluster);
    } else if (m_selection.best >= 0 && m_selection.best_power.w > 0.0f) {
        const TriangleRef ref = m_set.tri_refs[m_selection.best];
        float& first_power = m_first_shot[ref.mesh][ref.triangle];  // 0 until the triangle first shoots
        const bool first_time = first_power <= 0.0f;
        const float now = m_selection.best_power.w;  // read before a subdivision selects again
        if (m_detector && first_time && m_settings.subdivision_reflected && !area_light_triangle(ref) &&
            refines_for(luminance(glm::vec3(m_selection.best_power)), m_emitted)) {
            // Paper 4: subdivision is decided before a triangle shoots for the first time,
            // from its centre (the shooter is small against the scene). Lamps, suns and area
            // lights decided before the atlas was made (refine_for_direct_light); reflecting
            // triangles only when asked (Settings::subdivision_reflected).
            const GpuTri& t = m_set.tris[m_selection.best];
            glm::vec3 a(t.p[0]), b(t.p[1]), c(t.p[2]);
            VisibilityView view;
            view.origin = (a + b + c) / 3.0f;
            view.frame_t = frame_from_normal(glm::normalize(glm::cross(b - a, c - a)));
            view.near_far = {0.0f, far_distance()};
            maybe_subdivide({view}, false);
        }
        float& blocks = m_emitter_blocks[ref.mesh][ref.triangle];
        if (blocks > 0.0f && first_time && !emitter_casts_shadows(m_selection.best))
            blocks = 0.0f;  // no penumbra to resolve: shoot like any triangle
        m_last_shooter = {ref.mesh, ref.triangle};
        // Re-shots whose blocks are all stored replay them at the usual level (shot cache).
        const bool coarser = m_settings.coarse_reshots && !first_time && now <= first_power &&
                             !m_tri_cached[size_t(m_set.global[ref.mesh][ref.triangle])];
        double shot = luminance(glm::vec3(m_selection.best_power));
        if (first_time) {
            first_power = now;
            auto& cone = m_cone_loss[size_t(ref.mesh)];  // shot: its residual holds no more of it
            if (size_t(ref.triangle) < cone.size()) {
                shot = std::max(0.0, shot - cone[size_t(ref.triangle)]);  // the total never held it
                m_cone_unshot = std::max(0.0, m_cone_unshot - cone[size_t(ref.triangle)]);
                cone[size_t(ref.triangle)] = 0.0;
            }
        }
        m_batch_shot += shot;
        shoot_triangle(m_set.global[ref.mesh][ref.triangle], coarser);
    } else {
        return;
    }
    ++m_iterations;
    if (!take_queued()) select();
    check_finite("after the shot");
}

// float32 holds the solve only within the bounds of core/limits.h; the scene's scale is
// known once its elements are (their bounds).
void Engine::check_extent() const {
    if (m_elem_count == 0) return;
    const double extent = glm::length(m_bounds_max - m_bounds_min);
    if (extent > k_max_scene_extent || extent < k_min_scene_extent) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "the scene spans %g m; the solve runs in float32 and needs %g to %g m (check the scene's "
                      "unit scale)",
                      extent, k_min_scene_extent, k_max_scene_extent);
        throw InputError(buf);
    }
}

// The unshot power went non-finite: the solve left float32's range. The input bounds make
// this unreachable for inputs this engine accepts; if it happens all the same, stop with a
// reason rather than finish with Inf pages and NaN statistics.
void Engine::check_finite(const char* when) const {
    const glm::vec4 t = m_selection.total;
    if (std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && std::isfinite(t.w)) return;
    throw InputError(std::string("the solve left float32's range ") + when + " (iteration " +
                     std::to_string(m_iterations) + "): unshot power is not finite; lower the emission or "
                     "intensity, or bring the scene's scale nearer to metres");
}

double Engine::arrived_power() {
    flush_coarse(true);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    note_readback();  // after each lamp or sun shot (the power it delivered)
    double sum = 0.0;
    std::vector<glm::vec4> h;
    std::vector<GpuElem> el;
    for_chunks(m_elem_count, [&](size_t first, size_t count) {
        read_range(m_irradiance.id(), first, count, h);
        read_range(m_elems.id(), first, count, el);
        for (size_t i = 0; i < count; ++i)
            if (!el[i].passive()) sum += luminance(h[i]) * el[i].area;
    });
    return sum;
}

// The uniforms of an element shot, by the names gather.comp and receiver_cull.comp share
// (set_uniform ignores those a program does not have).
void Engine::set_shot_uniforms(const Program& p, const ElementShot& shot) {
    set_uniform(p, "u_deferred", shot.deferred ? 1 : 0);
    set_uniform(p, "u_skip_cluster", shot.skip_cluster);
    set_uniform(p, "u_polygon_range", shot.polygon_range);
    if (!shot.block_poly.empty()) set_uniform(p, "u_block_poly", shot.block_poly);
    set_uniform(p, "u_block_poly_count", int(shot.block_poly.size()));
    set_uniform(p, "u_block_poly_origin", shot.poly_origin);
    set_uniform(p, "u_block_poly_scale", shot.poly_scale);
    set_uniform(p, "u_block_poly_area", shot.poly_area);
    set_uniform(p, "u_sub_discs", shot.sub_discs ? k_sub_bins * k_sub_bins : 0);
    set_uniform(p, "u_mask", shot.mask);
    if (shot.mask != 0) {
        set_uniform(p, "u_mask_axis", shot.mask_axis);
        set_uniform(p, "u_mask_shape", shot.mask_shape);
    }
}

void Engine::write_shot_view(const VisibilityView& view, const ElementShot* shot) {
    ShotView v = shot_view_of(view);
    if (shot) {
        v.normal = shot->normal;
        v.area = shot->area;
        v.radiosity = shot->radiosity;
    }
    upload_shot_view(m_shot_view, v);
}

// shot: an element shot (null: a lamp, whose uniforms shoot_emitter has set).
// What every gather.comp program of a shot reads: the shot's (set_shot_uniforms) and its map's.
void Engine::set_gather_uniforms(const Program& gather, const VisibilityView& view, int skip_tri,
                                 const ElementShot* shot, const VisibilityPass& pass) {
    if (shot) {
        set_shot_uniforms(gather, *shot);
    } else {
        set_uniform(gather, "u_deferred", 0);
        set_uniform(gather, "u_skip_cluster", -1);
        set_uniform(gather, "u_mask", 0);
    }
    set_uniform(gather, "u_elem_count", int(m_elem_count));
    set_uniform(gather, "u_mode", view.mode);
    set_uniform(gather, "u_skip_tri", skip_tri);
    set_uniform(gather, "u_near_far", view.near_far);
    set_uniform(gather, "u_ortho_scale", view.ortho_scale);
    set_uniform(gather, "u_vis_res", pass.resolution());
    set_uniform(gather, "u_depth_tol", float(m_settings.depth_tolerance));
    set_uniform(gather, "u_neighbours", m_settings.neighbour_check ? 1 : 0);
    set_uniform(gather, "u_depth", 0);
    set_uniform(gather, "u_ldt", 1);
    set_uniform(gather, "u_tri_ids", 2);
}

const Program& Engine::gather_program(const ElementShot* shot, bool coarse_pass) {
    if (!shot) return m_gathers.lights();
    return m_gathers.element(coarse_pass ? GatherPrograms::Pass::Coarse : GatherPrograms::Pass::Fine, shot->sub_discs,
                             shot->probe);
}

void Engine::gather_common(const VisibilityView& view, int skip_tri, const ElementShot* shot) {
    const Program& gather = gather_program(shot);
    if (shot && shot->gpu_view) glBindBufferBase(GL_UNIFORM_BUFFER, k_shot_view_binding, m_shot_view.id());
    else write_shot_view(view, shot);
    m_timers.begin(Phase::Map);
    VisibilityPass& pass = view.mode == k_mode_directional ? sun_pass()
                           : (shot && shot->coarse && !shot->full_map && m_reflected_visibility) ? *m_reflected_visibility
                                                                               : *m_visibility;
    m_last_pass = &pass;
    pass.render(view, m_tris.id(), m_occluders, !shot);
    m_timers.begin(Phase::Gather);
    set_gather_uniforms(gather, view, skip_tri, shot, pass);
    if (shot && shot->coarse && m_coarse_count > 0) set_gather_uniforms(gather_program(shot, true), view, skip_tri, shot, pass);
    glUseProgram(gather.id());
    glBindTextureUnit(0, pass.depth_texture());
    glBindTextureUnit(2, pass.tri_texture());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m_irradiance.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, m_shot_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 14, m_tri_cluster.id());
    // Bound even where the pass does not touch them (coarse factors, lists, the probe's
    // counters): no gather ever runs with a buffer block left unbound.
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, m_coarse_acc.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, m_near_list.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 23, m_probe.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 30, m_tri_edges.id());
    gather_receivers(skip_tri, shot);
    m_timers.end();
    m_stats.element_updates += double(m_elem_count);
    ++m_stats.shooter_elements;
}

void Engine::begin_shots(int total) {
    m_shots_done = 0;
    m_shots_total = total;
    if (m_on_shot) m_on_shot(0, total);
}

void Engine::shot_done() {
    ++m_shots_done;
    if (m_on_shot) m_on_shot(m_shots_done, m_shots_total);
}

void Engine::shoot_emitter(const Emitter& e) {
    const Program& lights = m_gathers.lights();
    const std::vector<VisibilityView> views = emitter_views(e);
    if (e.kind == Emitter::Kind::Directional) {
        begin_shots(1);
        // Hard shadows take each element's lit share over its footprint (gather.comp
        // lit_share); the sky's directions are soft light together.
        set_uniform(lights, "u_supersample", e.sky ? 0 : 1);
        set_uniform(lights, "u_sun_dir", e.sun_dir);
        set_uniform(lights, "u_sun_irradiance", e.sun_irradiance);
        gather_common(views[0], -1);
        shot_done();
        return;
    }
    begin_shots(int(views.size()));
    set_uniform(lights, "u_supersample", 1);
    set_uniform(lights, "u_intensity", e.intensity);
    set_uniform(lights, "u_distribution", e.distribution);
    set_uniform(lights, "u_axis", e.axis);
    set_uniform(lights, "u_r0", e.r0);
    set_uniform(lights, "u_u0", e.u0);
    set_uniform(lights, "u_spot", e.spot);
    glBindTextureUnit(1, m_dummy_ldt.id());
    if (e.distribution == 2) {
        const auto& ldt = e.photometry->ldt;
        glBindTextureUnit(1, m_ldts.texture_for(e.photometry));
        set_uniform(lights, "u_ldt_shape", glm::vec3(float(ldt.gamma_max), float(ldt.width), float(ldt.height)));
    }
    for (size_t i = 0; i < views.size(); ++i) {
        set_uniform(lights, "u_strict_side", i > 0 ? 1 : 0);  // the plane belongs to the first
        gather_common(views[i], -1);
        shot_done();
    }
}

int Engine::usual_shoot_level(int tri) const {
    // Subdivision refines receivers (where the shadow boundary is), not shooters: a refined
    // tile shoots from blocks of the same world size as before, so it costs no extra shots
    // (shooting from 4x the blocks per level made the Cornell room's solve 4.5x slower).
    const TriangleRef r = m_set.tri_refs[tri];
    const int base = m_base_sizes[r.mesh][r.triangle];
    int level = m_settings.shoot_level;
    // Texel density (or normal-map matched tiles): a triangle's tile follows its size, but
    // its shot takes no more blocks per tile row than a uniform tile_size tile shoots from,
    // so density refines receivers, not shots (at shoot level 3 a 128-texel tile shot 16x16
    // blocks: the demo room at 40 texels/m took 31 s, 2523 block shots, now 15 s, 1221 as at
    // uniform tile 32, RMS 2.65% -> 2.53%). Smaller tiles keep shoot_level's fewer blocks.
    const Mesh& mesh = m_scene.meshes[size_t(r.mesh)];
    const bool density = m_settings.texels_per_metre > 0.0 || mesh.texels_per_metre > 0.0 || m_settings.match_normal_maps;
    if (density && mesh.tile_size == 0) {
        const int per_row = std::max(m_settings.tile_size >> m_settings.shoot_level, 1);
        while ((base >> (level + 1)) >= per_row) ++level;
    }
    for (int s = m_set.tris[tri].info.w; s > base; s >>= 1) ++level;
    return level;
}

int Engine::shoot_level_of(int tri) const {
    const TriangleRef r = m_set.tri_refs[tri];
    const int size = m_set.tris[tri].info.w;
    int level = usual_shoot_level(tri);
    // Emissive triangles of an area light: blocks per row nearest to their share of
    // emitter_blocks (about half of a tile's blocks cover the triangle), never coarser than
    // the level above unless emitter_blocks_cap. Nearest, not at least: a lamp of many small
    // triangles (the add-on's 80-triangle sphere lamp, 0.8 blocks each) keeps one block per
    // triangle, where rounding up split each into 2x2 (~4.5 shots per triangle, 360 map +
    // gather passes for a 64-block budget). With the cap a lamp of many triangles on the
    // usual tiles (a disc lamp's 24 at 16-texel tiles, 10 blocks each: 240 map + gather
    // passes over the street's 4.3 M elements, 90 of its 320 s) shoots ~its budget.
    const float want = m_emitter_blocks[r.mesh][r.triangle];
    if (want > 0.0f) {
        const int per_row = std::max(1, int(std::lround(std::sqrt(2.0f * want))));
        int fine = 0;
        while ((size >> (fine + 1)) >= per_row) ++fine;
        level = m_settings.emitter_blocks_cap ? fine : std::min(level, fine);
    }
    // A Spread profile is read at each block's centre, and it changes fast across a block of
    // a narrow lamp: one level finer (a 60-degree 0.5 m lamp 1 m above a floor: 2.3% -> 1.1%
    // per-point RMS for 26 -> 80 block shots; the mean is right at either, 1.0007 / 1.0000).
    if (m_scene.meshes[size_t(r.mesh)].spread_masked() && level > 0) --level;
    return level;
}

// Emitter blocks pay off only where something shadows the emitter's light (penumbrae);
// an unoccluded area light gets the same answer from its usual blocks (emissive square:
// 4x the time for nothing). One map from the triangle's centre and one counting gather,
// before its first shot; only for triangles whose emitter blocks would refine the level.
bool Engine::emitter_casts_shadows(int tri) {
    if (shoot_level_of(tri) >= usual_shoot_level(tri)) return true;  // no finer level to decide about
    const GpuTri& t = m_set.tris[tri];
    const glm::vec3 a(t.p[0]), b(t.p[1]), c(t.p[2]);
    const glm::vec3 cr = glm::cross(b - a, c - a);
    VisibilityView view;
    view.origin = (a + b + c) / 3.0f;
    view.frame_t = frame_from_normal(glm::normalize(cr));
    view.near_far = {0.0f, far_distance()};
    view.mode = k_mode_element;
    ElementShot probe;  // the disc term from the centre, every texel: only counts
    probe.coarse = false;
    probe.normal = glm::normalize(cr);
    probe.area = 0.5f * glm::length(cr);
    probe.probe = true;
    const GLuint zero[4] = {0, 0, 0, 0};
    glNamedBufferSubData(m_probe.id(), 0, sizeof zero, zero);
    gather_common(view, tri, &probe);
    GLuint counts[2] = {0, 0};
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(m_probe.id(), 0, sizeof counts, counts);
    note_readback();
    ++m_stats.emitter_probes;
    // Beyond a few receivers at silhouettes, which the neighbour check may count either way.
    return counts[1] > std::max<GLuint>(8, (counts[0] + counts[1]) / 500);
}

void Engine::dispatch_shooter_build(int tri, int level, int blocks) {
    flush_coarse_of(tri, -1);  // the light its coarse receivers hold is part of what it shoots
    glUseProgram(m_shooter_build.id());
    set_uniform(m_shooter_build, "u_tri", tri);
    set_uniform(m_shooter_build, "u_level", level);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, m_shooters.id());
    glDispatchCompute(GLuint(blocks), 1, 1);
}

std::vector<ShooterElement> Engine::build_shooters(int tri, int level) {
    const int per_row = std::max(m_set.tris[tri].info.w >> level, 1);
    PhaseScope phase(m_timers, Phase::Shooters);
    dispatch_shooter_build(tri, level, per_row * per_row);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    auto all = read_buffer<ShooterElement>(m_shooters.id(), size_t(per_row * per_row));
    note_readback();  // the blocks' merge and outlines are made here (merge_uniform_blocks)
    std::vector<ShooterElement> out;
    for (const auto& s : all)  // blocks without power stay: they keep their siblings apart
        if (s.pos_area.w > 0.0f && glm::dot(glm::vec3(s.normal), glm::vec3(s.normal)) > 0.0f) out.push_back(s);
    return out;
}

void Engine::shoot_triangle(int tri, bool coarser) {
    const float far = far_distance();
    int level = shoot_level_of(tri);
    const TriangleRef ref = m_set.tri_refs[tri];
    const glm::vec3 e = m_scene.meshes[ref.mesh].emission[ref.triangle];
    if (coarser && !emits(e) && (m_set.tris[tri].info.w >> level) > 1) {  // not yet one block
        ++level;
        ++m_stats.coarse_reshots;
    }
    const float polygon_range = block_polygon_range();
    const GpuTri& gt = m_set.tris[tri];
    // One block and no shot cache (whose keys and rows the loop below keeps): nothing to
    // merge or skip, so nothing the CPU must read first.
    if ((gt.info.w >> level) <= 1 && !m_use_cache) {
        shoot_one_block(tri, level);
        return;
    }
    const float tolerance = emits(e) ? 0.0f : float(m_settings.merge_tolerance);  // emitters: blocks for penumbrae
    std::vector<LevelledShooter> shooters =
        merge_uniform_blocks(build_shooters(tri, level), level, glm::ivec2(gt.tile.x, gt.tile.y), gt.info.w, tolerance);
    shooters.erase(std::remove_if(shooters.begin(), shooters.end(),
                                  [](const LevelledShooter& l) { return !(l.s.power.w > 0.0f); }),
                   shooters.end());
    begin_shots(int(shooters.size()));
    bool all_stored = m_use_cache && level == shoot_level_of(tri);
    // The blocks' reflected light meets at the coarse receivers (flush_coarse). Nothing in
    // this loop reads a receiver's radiosity: each block shoots the power build_shooters read
    // before it.
    share_block_list(tri, shooters);
    for (const auto& [s, s_level] : shooters) {
        const uint64_t key = ShotCache::key(tri, s_level, int(s.block.x), int(s.block.y));
        if (m_use_cache) {
            if (const GLuint row = m_cache.find(key)) {
                replay_shot(s, row);
                shot_done();
                continue;
            }
        }
        const GLuint row = m_use_cache ? m_cache.store(key) : 0;
        all_stored = all_stored && row != 0;
        VisibilityView view;
        view.origin = glm::vec3(s.pos_area);
        view.frame_t = frame_from_normal(glm::vec3(s.normal));
        view.near_far = {0.0f, far};
        view.mode = k_mode_element;
        ElementShot shot;
        shot.radiosity = glm::vec3(s.power) / s.pos_area.w;
        shot.deferred = m_normalise || row != 0;  // a stored row is written by shot_apply.comp
        shot.coarse = !emits(e);  // direct light: per texel
        shot.normal = glm::vec3(s.normal);
        shot.area = s.pos_area.w;
        shot.polygon_range = polygon_range;
        const glm::dvec3 centre(s.pos_area);
        set_block_shape(shot, tri, glm::ivec2(int(s.block.x), int(s.block.y)), s_level, &centre);
        set_emission_profile(shot, tri);
        gather_common(view, tri, &shot);
        // A masked shot reaches only its cone: scaling it to its map's covered hemisphere
        // would spread the cone's light over the whole of it.
        if (shot.deferred) normalise_and_apply(m_normalise && shot.mask == 0, row);
        shot_done();
    }
    m_share_list = false;
    if (all_stored) m_tri_cached[size_t(tri)] = 1;
    m_stats.shot_cache_rows = std::max(m_stats.shot_cache_rows, m_cache.rows());
    m_stats.shot_cache_bytes = std::max(m_stats.shot_cache_bytes, m_cache.bytes());
}

float Engine::block_polygon_range() const {
    return m_settings.form_factor == FormFactor::Polygon ? k_polygon_range : k_near_block;
}

void Engine::set_block_shape(ElementShot& shot, int tri, glm::ivec2 block_texel, int level, const glm::dvec3* origin) {
    const TriangleRef ref = m_set.tri_refs[tri];
    const auto poly = block_polygon(m_layout.tiles[ref.mesh][ref.triangle], m_set.tris[tri], block_texel, level);
    glm::dvec3 at = origin ? *origin : glm::dvec3(0.0);
    if (!origin && !poly.empty()) {
        for (const auto& v : poly) at += glm::dvec3(v);
        at /= double(poly.size());
    }
    // Offsets from a point of the block, in double here: the shader adds them to (origin - x),
    // so a small block far from the world origin keeps its shape in float32.
    shot.poly_origin = glm::vec3(at);
    for (const auto& v : poly) shot.block_poly.emplace_back(glm::dvec3(v) - glm::dvec3(shot.poly_origin));
    double poly_area = 0.0;  // fan from vertex 0: the outline is convex
    const auto& o = shot.block_poly;
    for (size_t i = 2; i < o.size(); ++i)
        poly_area += 0.5 * glm::length(glm::cross(glm::dvec3(o[i - 1] - o[0]), glm::dvec3(o[i] - o[0])));
    if (shot.gpu_view) {
        shot.poly_area = float(poly_area);  // the element area is the GPU's (gather.comp block_form_factor)
        return;
    }
    const double ratio = poly_area > 0.0 ? double(shot.area) / poly_area : 1.0;
    shot.poly_scale = float(std::clamp(ratio, 0.5, 2.0));
}

void Engine::set_emission_profile(ElementShot& shot, int tri) const {
    const Mesh& mesh = m_scene.meshes[size_t(m_set.tri_refs[tri].mesh)];
    if (mesh.spot_masked) {
        shot.mask = 1;
        shot.mask_axis = glm::normalize(mesh.spot_cone.axis);
        shot.mask_shape = spot_shape(mesh.spot_cone.spot_size, mesh.spot_cone.spot_blend, mesh.spot_cone.cosine_falloff);
    } else if (mesh.spread_masked()) {
        shot.mask = 2;
        shot.mask_shape = spread_shape(mesh.spread);
    }
}

void Engine::write_view_on_gpu(int cluster) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 25, m_cluster_flags.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 26, m_shot_view.id());
    glUseProgram(m_view_writer.id());
    set_uniform(m_view_writer, "u_cluster", cluster);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_UNIFORM_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
}

// shooter_build.comp for the one block (it zeroes the triangle's residual), shot_view.comp for
// its view, then the map, cull, gather and apply as any block's: the CPU knows the block's
// outline (the tile's geometry) and its profile, the GPU its centre, normal and power. The
// outline's offsets are from its own centroid (the block's centre is the GPU's).
void Engine::shoot_one_block(int tri, int level) {
    const TriangleRef ref = m_set.tri_refs[tri];
    const GpuTri& gt = m_set.tris[tri];
    {
        PhaseScope phase(m_timers, Phase::Shooters);
        dispatch_shooter_build(tri, level, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        write_view_on_gpu(-1);
    }
    check_gl("build one-block shooter");
    begin_shots(1);
    ElementShot shot;
    shot.gpu_view = true;
    shot.deferred = m_normalise;
    shot.coarse = !emits(m_scene.meshes[ref.mesh].emission[ref.triangle]);  // direct light: per texel
    shot.polygon_range = block_polygon_range();
    set_block_shape(shot, tri, glm::ivec2(gt.tile.x, gt.tile.y), level, nullptr);  // from its centroid
    set_emission_profile(shot, tri);
    VisibilityView view;
    view.near_far = {0.0f, far_distance()};
    view.mode = k_mode_element;
    gather_common(view, tri, &shot);
    if (shot.deferred) normalise_and_apply(m_normalise && shot.mask == 0, 0);
    shot_done();
}

// The stored row holds the shot's final form factors (scale included), so a replay is
// shot_apply.comp reading them in place of a new gather's: unscaled, nothing stored.
void Engine::replay_shot(const ShooterElement& s, GLuint row) {
    PhaseScope phase(m_timers, Phase::Replay);
    ShotView v;  // what shot_apply.comp reads of it: the radiosity
    v.area = s.pos_area.w;
    v.radiosity = glm::vec3(s.power) / s.pos_area.w;
    upload_shot_view(m_shot_view, v);
    apply_shot(row, false, false, 0);
    ++m_stats.replayed_shots;
}

// shot_apply.comp over every element: form factors from `factors` (or, coarse, from the
// coarse receivers), scaled by binding 22 when `normalised`, stored into `row` when not 0.
void Engine::apply_shot(GLuint factors, bool coarse, bool normalised, GLuint row) {
    if (coarse && !row) {  // a stored row needs every element: shot_apply.comp's full pass
        apply_listed(normalised);
        return;
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m_irradiance.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, factors);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, m_shot_scale_buf.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 28, row ? row : m_shot_ff.id());  // unwritten without a row
    if (coarse) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, m_coarse_of.id());
    }
    glUseProgram(m_shot_apply.id());
    set_uniform(m_shot_apply, "u_elem_count", int(m_elem_count));
    set_uniform(m_shot_apply, "u_from_coarse", coarse ? 1 : 0);
    set_uniform(m_shot_apply, "u_normalised", normalised ? 1 : 0);
    set_uniform(m_shot_apply, "u_store_row", row ? 1 : 0);
    dispatch_1d(m_elem_count, 256);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// Over the coarse receivers the shot reached (into coarse_acc, for flush_coarse), then over
// the near list's elements: at 50 k triangles the full pass was about half of the normalise
// phase, and most of its invocations found nothing to apply (listed_apply.comp).
void Engine::apply_listed(bool normalised) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m_irradiance.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, m_shot_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, m_near_args.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, m_shot_scale_buf.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, m_coarse_acc.id());
    for (const Buffer* list : {&m_coarse_list, &m_near_list}) {
        const Program& apply = list == &m_coarse_list ? m_listed_to_acc : m_listed_apply;
        set_uniform(apply, "u_normalised", normalised ? 1 : 0);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, list->id());
        dispatch_list(apply, 64);
    }
    m_coarse_pending = true;  // the coarse list's light is in coarse_acc
}

size_t Engine::shoot_blocks(int tri) const {
    const size_t per_row = size_t(std::max(m_set.tris[tri].info.w >> shoot_level_of(tri), 1));
    return per_row * per_row;
}

size_t Engine::shooter_block_count() const {
    size_t blocks = 0;
    for (size_t t = 0; t < m_set.tris.size(); ++t) blocks += shoot_blocks(int(t));
    return blocks;
}

void Engine::reset_shot_cache() {
    m_cache.reset(m_elem_count, m_use_cache ? size_t(m_settings.shot_cache_mb) << 20 : 0);
    m_tri_cached.assign(m_set.tris.size(), 0);
}

size_t Engine::partial_count(size_t receivers) const {
    const size_t half = size_t(m_settings.visibility_resolution / 2);  // shot_sum.comp samples every second texel
    size_t items = std::max(receivers, half * half);
    return (items + 255) / 256;
}

// Scales the element shot just gathered so that the receivers take exactly the cosine-
// weighted part of the hemisphere the (tessellated) visibility map shows covered: what the
// exact form factors would sum to. Discretised form factors gain or lose up to ~1% per shot,
// which high reflectances multiply by up to 1/(1-ρ).
void Engine::normalise_and_apply(bool normalise, GLuint row, int cluster) {
    const bool coarse = m_last_shot_coarse;
    PhaseScope phase(m_timers, Phase::Normalise);
    if (normalise) shot_scale(cluster);
    apply_shot(m_shot_ff.id(), coarse, normalise, row);
    m_last_shot_coarse = false;
}

// The normalisation scale of the shot just gathered (shot_sum*.comp, shot_scale.comp) and
// its map's back-face share into binding 22; for a cluster shot also whether it is undone
// (a buried point: binding 25, read by shot_view.comp and cluster_zero.comp).
void Engine::shot_scale(int cluster) {
    const bool coarse = m_last_shot_coarse;
    // Coarse: a grid for the map's texels, each invocation also summing a run of coarse receivers.
    const size_t groups = partial_count(coarse ? 0 : m_elem_count);
    if (groups > 65535) throw GpuError("normalise shot", "too many elements for one reduction dispatch");
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, m_shot_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, m_partials.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, m_shot_scale_buf.id());
    if (coarse) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, m_coarse_members.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, m_coarse_ranges.id());
    }
    const Program& sum = coarse ? m_shot_sum_coarse : m_shot_sum;
    glUseProgram(sum.id());
    if (coarse) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, m_coarse.id());
        const size_t invocations = groups * 256;
        set_uniform(sum, "u_coarse_count", int(m_coarse_count));
        set_uniform(sum, "u_chunk", int((m_coarse_count + invocations - 1) / invocations));
    } else {
        set_uniform(sum, "u_elem_count", int(m_elem_count));
    }
    set_uniform(sum, "u_vis_res", m_last_pass->resolution());  // the map of the shot just gathered
    set_uniform(sum, "u_front", 1);
    glBindTextureUnit(1, m_last_pass->front_texture());
    glDispatchCompute(GLuint(groups), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(m_shot_scale.id());
    set_uniform(m_shot_scale, "u_partials", int(groups));
    set_uniform(m_shot_scale, "u_cluster", cluster);
    if (cluster >= 0) {
        set_uniform(m_shot_scale, "u_buried_share", k_buried_share);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, m_shooters.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 25, m_cluster_flags.id());
    }
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

std::vector<std::vector<int>> Engine::tile_sizes() const {
    std::vector<std::vector<int>> out = m_base_sizes;
    for (size_t m = 0; m < out.size(); ++m)
        for (size_t t = 0; t < out[m].size(); ++t)
            out[m][t] = std::min(out[m][t] << m_levels[m][t], m_settings.max_page_size);
    return out;
}

float Engine::far_distance() const {
    return float(glm::length(m_bounds_max - m_bounds_min)) * 1.01f + 1e-6f;
}

// The maps an emitter shoots through: one orthographic map for a parallel light; for a
// point emitter, the hemisphere around its main axis (the stereographic map is least
// distorted there) and the opposite one only if its distribution reaches it.
std::vector<VisibilityView> Engine::emitter_views(const Emitter& e) const {
    const float far = far_distance();
    VisibilityView v;
    v.origin = e.position;
    v.near_far = {0.0f, far};
    if (e.kind == Emitter::Kind::Directional) {
        float r = 0.5f * far;
        v.origin = glm::vec3((m_bounds_min + m_bounds_max) * 0.5);
        v.mode = k_mode_directional;
        v.frame_t = frame_from_normal(-e.sun_dir);
        v.ortho_scale = {1.0f / r, 1.0f / r, -1.0f / r};
        return {v};
    }
    v.mode = k_mode_point;
    v.frame_t = frame_from_normal(e.axis);
    bool back_hemisphere = true;
    if (e.distribution == 1) back_hemisphere = e.spot.x < 0.0f;
    if (e.distribution == 2) back_hemisphere = e.photometry->ldt.gamma_max > 90.0;
    if (!back_hemisphere) return {v};
    VisibilityView back = v;
    back.frame_t = frame_from_normal(-e.axis);
    return {v, back};
}

// Settings::refine_max_tile: flagged triangles whose next level's tile would exceed it stay
// as they are (Stats::refine_capped counts each triangle once).
void Engine::drop_capped(std::vector<TriangleRef>& flagged) {
    const int cap = m_settings.refine_max_tile;
    if (cap <= 0) return;
    flagged.erase(std::remove_if(flagged.begin(), flagged.end(),
                                 [&](const TriangleRef& r) {
                                     const size_t m = size_t(r.mesh), t = size_t(r.triangle);
                                     if ((m_base_sizes[m][t] << (m_levels[m][t] + 1)) <= cap) return false;
                                     m_capped.insert({r.mesh, r.triangle});
                                     return true;
                                 }),
                  flagged.end());
    m_stats.refine_capped = m_capped.size();
}

void Engine::maybe_subdivide(const std::vector<VisibilityView>& views, bool light_shot) {
    auto t0 = std::chrono::steady_clock::now();
    for (int pass = 0; pass < m_settings.subdivision_levels; ++pass) {
        const int t = int(m_set.tris.size());
        std::vector<char> flag(t, 0);
        for (const auto& view : views) {
            m_detector->mark_boundaries(view, m_tris.id(), m_occluders, m_settings, light_shot, flag);
            note_readback();  // its counts
        }
        std::vector<TriangleRef> flagged;
        for (int i = 0; i < t; ++i)
            if (flag[i]) flagged.push_back(m_set.tri_refs[i]);
        drop_capped(flagged);
        const auto levels_before = m_levels;
        if (flagged.empty() || refine_levels(m_scene, flagged, m_settings.subdivision_levels, m_levels) == 0) break;
        if (!rebuild_atlas()) {
            // Over the memory limit: keep the atlas as it is and refine nothing more.
            m_levels = levels_before;
            m_detector.reset();
            break;
        }
    }
    m_stats.subdivision_s += seconds_since(t0);
}

bool Engine::rebuild_atlas() {
    const size_t n = m_elem_count;
    AtlasLayout layout = layout_atlas(m_scene, m_settings, tile_sizes());
    {
        // The refined atlas's buffers beside the old elements read back for resampling.
        MemoryEstimate est = estimate_memory(m_scene, m_settings, layout);
        est.host_bytes += double(n) * (sizeof(GpuElem) + 32);
        try {
            check_memory(est, m_limits, m_settings, "refining at shadow boundaries");
        } catch (const MemoryLimitError& e) {
            m_stats.refinement_stopped = e.what();
            return false;
        }
        m_stats.memory_estimate_bytes = std::max(m_stats.memory_estimate_bytes, est.peak_bytes(m_limits.software));
        m_stats.memory_estimate_device_bytes = std::max(m_stats.memory_estimate_device_bytes, est.device_bytes);
    }
    flush_coarse(true);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    auto res = read_buffer<glm::vec4>(m_residual.id(), n);
    auto irr = read_buffer<glm::vec4>(m_irradiance.id(), n);
    m_set.elems = read_buffer<GpuElem>(m_elems.id(), n);  // resampling reads the old elements
    AtlasLayout old_layout = std::move(m_layout);
    ElementSet old_set = std::move(m_set);
    m_layout = std::move(layout);
    m_set = order_triangles(m_scene, m_layout);
    build_elements(m_scene, m_layout, rasterize_occupancy(m_layout, raster_corners(m_set, m_layout)), m_set);
    // Children inherit the parent's radiosity and residual by linear interpolation (paper 4);
    // the unshot power of every triangle is kept exactly.
    upload(resample_elements(old_set, old_layout, m_set, m_layout, res, true),
           resample_elements(old_set, old_layout, m_set, m_layout, irr, false));
    std::vector<glm::vec4>().swap(m_set.emission);
    upload_elements();
    build_cluster_buffers();
    build_receiver_buffers();
    reset_shot_cache();  // element indices changed: every stored row is stale
    seed_capture();  // new triangles: their shares are not measured yet
    select();
    m_refined_growth = (1.0 + m_refined_growth) * double(m_elem_count) / double(std::max<size_t>(n, 1)) - 1.0;
    record_atlas_stats();
    return true;
}

double Engine::remaining_error(double capture, double lit_area, double lit_radiosity, double lit_rho) const {
    // The missing radiosity ρ̄ A(c) relative to the mean radiosity of the surfaces that do not
    // emit, with their own ρ̄: in the street (a lamp disc and headlights, 5% of the texels, 30x
    // the others' mean) the mean over every surface made 1.8% of what was 7.3% on the lit ones
    // at 90% shot. Where every surface emits (a furnace), the mean over all of them.
    const glm::dvec3 missing = ambient(capture);
    if (lit_area > 1e-9 * m_set.total_area && lit_radiosity > 0.0)
        return lit_rho * luminance(missing) / lit_radiosity;  // (ρ̄ over their area) x missing / (mean over it)
    return m_stats.mean_radiosity > 0.0 ? luminance(m_reflectance_avg * missing) / m_stats.mean_radiosity : 0.0;
}

glm::dvec3 Engine::ambient(double capture) const {
    // Eqs. 4-6: A = R Σ ΔB_j A_j / Σ A, R = 1 / (1 - ρ_avg), per channel; with the share c of
    // the unshot power that can land (Stats::capture), A = c R Σ ΔB_j A_j / Σ A, R = 1 / (1 - ρ_avg c).
    if (m_set.total_area <= 0.0) return glm::dvec3(0.0);
    glm::dvec3 r = 1.0 / glm::max(glm::dvec3(1e-6), 1.0 - m_reflectance_avg * capture);
    return capture * r * unshot_triangle_power() / m_set.total_area;
}

void Engine::release_solve_buffers() {
    take_buried_count();
    flush_coarse(true);  // the light coarse_acc still holds, before it goes
    release({&m_regions, &m_cluster_flags, &m_coarse, &m_coarse_of, &m_coarse_ff, &m_near_list, &m_coarse_list, &m_coarse_acc, &m_coarse_radius, &m_near_args, &m_coarse_members,
             &m_coarse_ranges, &m_tri_coarse, &m_shot_ff, &m_partials, &m_cluster_tris, &m_cluster_ranges, &m_cluster_runs, &m_cluster_power,
             &m_cluster_best, &m_tri_cluster, &m_sub_discs});
    m_coarse_count = 0;
    std::vector<ClusterFrame>().swap(m_cluster_frames);
    m_cache.reset(0, 0);  // the stored rows: up to shot_cache_mb
}

void Engine::release(std::initializer_list<Buffer*> buffers) {
    for (Buffer* b : buffers) b->reset();
    // Deleting unbinds them from the context, but the driver keeps them bound until the next
    // dispatch passes it the context's bindings: without this one
    // llvmpipe kept ~2/3 of the solve buffers' host memory through the read-back (198 k
    // triangles: the result phase's peak 211 -> 200 bytes per element, bench_memory.py).
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
    glUseProgram(m_release_bindings.id());
    glDispatchCompute(1, 1, 1);
    glFinish();
    return_free_memory();
}

// Every shot adds rho * E to an element's radiosity and E to its irradiance (gather.comp,
// shot_apply.comp, listed_apply.comp), so the solve keeps only the irradiance and the
// radiosity is its triangle's emission plus rho times that: 16 bytes per element less in
// the solve's buffers (issue 10: on llvmpipe they are host memory).
const glm::vec3& Engine::emission_of(const GpuElem& el) const {
    const TriangleRef r = m_set.tri_refs[el.tri];
    return m_scene.meshes[r.mesh].emission[r.triangle];
}

Result Engine::finish() {
    auto t0 = std::chrono::steady_clock::now();
    take_buried_count();
    Result result;
    const glm::dvec3 unshot_ambient = ambient();
    const glm::vec3 amb = m_settings.ambient ? glm::vec3(unshot_ambient) : glm::vec3(0.0f);
    const size_t n = m_elem_count;
    // The answer per element; pages are made from it on demand (core/result_pages.cpp).
    for (const auto& page : m_layout.pages) {
        ResultPage rp;
        rp.mesh = page.mesh;
        rp.size = page.size;
        if (page.tri_begin < page.tri_end) {
            const GpuTri& last = m_set.tris[page.tri_end - 1];
            rp.first = size_t(m_set.tris[page.tri_begin].info.x);
            rp.count = size_t(last.info.x + last.info.y) - rp.first;
        }
        result.pages.push_back(rp);
    }
    result.dilation_passes = m_settings.dilation_passes;
    result.smooth_edges = smooth_edges(m_scene, m_layout);
    result.radiosity.resize(n);
    result.irradiance.resize(n);
    result.texels.resize(n);
    flush_coarse(true);
    m_timers.begin(Phase::Post);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    double absorbed = 0.0, unshot = 0.0, arrived = 0.0, shot_radiosity = 0.0;
    // The surfaces that do not emit: the remaining error is relative to what they show (a
    // lamp mesh's own radiosity, ~30x the street's mean, is not what a lightmap misses).
    double lit_area = 0.0, lit_radiosity = 0.0, lit_rho = 0.0;
    std::vector<GpuElem> el;
    std::vector<glm::vec4> h, u;
    std::vector<RegionSums> regions(m_sight_rays > 0 ? m_clusters.ranges.size() : 0);
    for_chunks(n, [&](size_t first, size_t count) {
        read_range(m_elems.id(), first, count, el);
        read_range(m_irradiance.id(), first, count, h);
        read_range(m_residual.id(), first, count, u);
        for (size_t i = 0; i < count; ++i) {
            const double a = el[i].area;
            const glm::vec3 rho = el[i].rho;
            const glm::vec3& e = emission_of(el[i]);
            const glm::vec3 b = e + rho * glm::vec3(h[i]);
            if (!el[i].passive()) {  // passive elements are not in the energy balance
                absorbed += luminance((glm::vec3(1.0f) - rho) * glm::vec3(h[i])) * a;
                unshot += luminance(u[i]) * a;
                arrived += luminance(h[i]) * a;
                shot_radiosity += luminance(b) * a;
                if (!emits(e)) {
                    lit_area += a;
                    lit_radiosity += luminance(b) * a;
                    lit_rho += luminance(rho) * a;
                }
            }
            // A work plane's (passive) irradiance is checked too, though it never shoots.
            if (!regions.empty())
                if (const int c = m_clusters.tri_cluster[el[i].tri]; c >= 0) {
                    const bool passive = el[i].passive();
                    RegionSums& r = regions[size_t(c)];
                    r.area += a;
                    r.unshot += passive ? 0.0 : luminance(u[i]) * a;
                    r.rho_area += passive ? 0.0 : luminance(rho) * a;
                    r.centre_area += double(a) * glm::dvec3(el[i].pos);
                    r.lit_area += a;  // less an emissive cluster's (regions_now), as on the GPU
                    r.shown += luminance(h[i]) * a;
                }
            if (!std::isfinite(b.x + b.y + b.z) || !std::isfinite(h[i].x + h[i].y + h[i].z))
                throw InputError("the solve left float32's range: element " + std::to_string(first + i) +
                                 " has a non-finite radiosity; lower the emission or intensity, or bring the "
                                 "scene's scale nearer to metres");
            // The ambient term is for display only: weighted by ρ for radiosity, 1 for irradiance.
            result.radiosity[first + i] = b + rho * amb;
            result.irradiance[first + i] = glm::vec3(h[i]) + amb;
            result.texels[first + i] = el[i].texel;
        }
    });
    m_timers.end();
    m_timers.collect();
    m_stats.phase_s = m_timers.seconds();
    m_stats.iterations = m_iterations;
    m_stats.refined_triangles = 0;
    for (const auto& lv : m_levels)
        for (int l : lv) {
            m_stats.refined_triangles += (l > 0);
            m_stats.max_level = std::max(m_stats.max_level, l);
        }
    for (auto& e : m_stats.effects)
        if (e.name == "adaptive_subdivision" && m_settings.subdivision_levels > 0) {
            e.on = m_stats.refined_triangles > 0;
            // The cost: every shot gathers the added elements too.
            char cost[160];
            std::snprintf(cost, sizeof cost, ": %zu elements, +%.0f%% for the refined tiles; %.2f s to detect and refine",
                          m_elem_count, 100.0 * m_refined_growth, m_stats.subdivision_s);
            const std::string looked = m_settings.subdivision_reflected ? "no shooter" : "no lamp, sun or emissive triangle";
            e.reason = e.on ? std::to_string(m_stats.refined_triangles) + " triangles refined at shadow boundaries (up to level " +
                                  std::to_string(m_stats.max_level) + ")" + cost
                            : looked + " saw a shadow boundary: nothing subdivided";
            if (m_stats.penumbra_resolved > 0) {
                const std::string wide = std::to_string(m_stats.penumbra_resolved) +
                                         " at an area light's shadow edge left as they are (penumbra over 2 texels wide)";
                e.reason = e.on ? e.reason + "; " + wide : wide + ": nothing subdivided";
            }
            if (m_stats.refine_capped > 0) {
                const std::string capped = std::to_string(m_stats.refine_capped) + " whose tile is at refine_max_tile = " +
                                           std::to_string(m_settings.refine_max_tile) + " texels left as they are";
                e.reason = e.on ? e.reason + "; " + capped : capped + ": nothing subdivided";
            }
            if (!m_stats.refinement_stopped.empty())
                e.reason = e.on ? e.reason + "; stopped there: " + m_stats.refinement_stopped
                                : "shadow boundaries found but not refined: " + m_stats.refinement_stopped;
        }
    m_stats.absorbed_power = absorbed;
    m_stats.unshot_power = std::max(0.0, unshot - m_cone_unshot) + m_emitter_unshot;
    m_stats.arrived_power = arrived;
    m_stats.emitted_power = m_emitted;
    m_stats.shot_fraction = convergence();
    m_stats.ambient = m_settings.ambient ? unshot_ambient : glm::dvec3(0.0);
    m_stats.mean_radiosity = m_set.total_area > 0.0 ? shot_radiosity / m_set.total_area : 0.0;
    // What can still arrive: the ambient term's closed-scene assumption (eqs. 4-6: all unshot
    // power lands, re-reflected 1/(1-ρ) times) scaled by the share c of their shot power that
    // the surfaces' shots so far delivered to surfaces (1 in a closed room, near 0 for an open
    // plane, whose light goes to the sky), with 1/(1-ρc) for the re-reflections. Unknown until
    // a surface has shot: 1, as before.
    double capture = 1.0;
    const double surface_shot = shot_radiosity - unshot, surface_arrived = arrived - m_lamp_arrived;
    if (m_lamp_arrived >= 0.0 && surface_shot > 1e-6 * std::max(shot_radiosity, 1e-30))
        capture = std::clamp(surface_arrived / surface_shot, 0.0, 1.0);
    m_stats.capture = capture;
    m_stats.estimated_error = remaining_error(capture, lit_area, lit_radiosity, lit_rho);
    m_stats.region_error = final_region_error(regions);
    m_stats.post_s = seconds_since(t0);
    result.layout = m_layout;
    result.stats = m_stats;
    check_gl("finish");
    return result;
}

}  // namespace rb::gpu
