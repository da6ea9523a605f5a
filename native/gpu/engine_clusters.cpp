// Shooter clusters (atlas/clusters.h, issue 10): selection over clusters and the cluster
// shot. A cluster shoots as one Lambertian element (eq. 2's disc term with the cluster's
// area) from one visibility map, normalised to the map's covered hemisphere so that every
// cluster shot delivers exactly what it should (its power spreads over a larger, less
// planar patch than a block's, where the disc term alone gains or loses a few per cent).
#include <algorithm>

#include "atlas/cluster_probe.h"
#include "core/errors.h"
#include "gpu/buffer_io.h"
#include "gpu/engine.h"
#include "gpu/selection_batch.h"
#include "gpu/shader_library.h"

namespace rb::gpu {
namespace {

// The cluster's brightest triangle shoots alone (the paper's per-block shot) while it holds
// at least this share of the cluster's unshot power: a triangle lit by a lamp keeps its
// full resolution; a cluster whose light is spread over many triangles shoots once.
constexpr float k_alone_share = 0.5f;
// Receivers within sqrt(k x spread area) of a cluster shot take its sub-discs
// (atlas/cluster_frame.h), the rest the one disc. Box room of the scaling bench at 99%:
// 2.9 k triangles 3.76% RMS with the one disc, 2.50% with sub-discs at k = 8; 10.6 k
// 3.8% -> 2.60%, and k = 24 gave 2.59%. (The exact polygon of the cluster's outline, as a
// block has, was tried first: 2.57% here, but it spreads the power evenly over the outline,
// and a cluster's light is rarely even: the demo room's ceiling read -3.6% from its walls,
// a floor in a wall's shadow lit the wall 6% too bright.)
constexpr float k_cluster_near = 8.0f;

}  // namespace

void Engine::build_cluster_buffers() {
    m_clusters = {};
    m_sight_first.clear();
    m_sight.clear();
    m_sight_rays = 0;
    // Without cluster shots (under 2 000 triangles) the clusters are still built and probed
    // for the region check alone (engine_regions.cpp): a small house's interior is as dark
    // at the target as a large one's. Not split near what they light: nothing shoots from them.
    if (m_use_clusters || m_settings.region_check) {
        const std::vector<bool> occludes = occluding_triangles();
        std::vector<bool> alone(m_set.tris.size(), false);
        for (size_t g = 0; g < m_set.tris.size(); ++g) {
            const TriangleRef r = m_set.tri_refs[g];
            // Calculation surfaces never hold power: alone, they stay out of the clusters' areas.
            alone[g] = emits(m_scene.meshes[r.mesh].emission[r.triangle]) || !occludes[g];
        }
        ClusterProbe probe = probe_clusters(m_set, build_clusters(m_set, alone, m_settings.cluster_cells), occludes,
                                            far_distance(), m_use_clusters ? m_settings.cluster_splits : 0);
        m_clusters = std::move(probe.clusters);
        m_cluster_capture = std::move(probe.capture);
        m_sight_first = std::move(probe.sight_first);
        m_sight = std::move(probe.sight);
        m_sight_rays = probe.rays;
        if (m_use_clusters) m_stats.cluster_splits = size_t(probe.splits);
    }
    m_cluster_frames.clear();
    m_cluster_frames.reserve(m_clusters.ranges.size());
    if (m_use_clusters)  // the near field of cluster shots; the region check has no use for it
        for (size_t c = 0; c < m_clusters.ranges.size(); ++c) m_cluster_frames.push_back(cluster_frame(m_set, m_clusters, int(c)));
    m_sub_discs = make_buffer(GLsizeiptr(2 * k_sub_bins * k_sub_bins * sizeof(glm::vec4)), nullptr);  // centre+power, area
    m_cluster_tris = upload_vector(m_clusters.tris);
    upload_cluster_ranges();
    m_tri_cluster = upload_vector(m_clusters.tri_cluster);
    const size_t c = std::max<size_t>(m_clusters.ranges.size(), 1);
    m_cluster_power = make_buffer(GLsizeiptr(c * sizeof(glm::vec4)), nullptr);
    m_cluster_best = make_buffer(GLsizeiptr(c * sizeof(glm::vec4)), nullptr);
    m_parent_ranges = upload_vector(m_clusters.parents);
    const size_t p = std::max<size_t>(m_clusters.parents.size(), 1);
    m_parent_power = make_buffer(GLsizeiptr(p * sizeof(glm::vec4)), nullptr);
    m_parent_best = make_buffer(GLsizeiptr(p * sizeof(glm::vec4)), nullptr);
    take_buried_count();  // a rebuild (refinement) starts the flags again
    m_cluster_flags = make_buffer(GLsizeiptr((4 + c) * sizeof(GLuint)), nullptr);
    const GLuint zero = 0;
    glClearNamedBufferData(m_cluster_flags.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    build_region_buffers();
    m_stats.clusters = m_use_clusters ? m_clusters.ranges.size() : 0;  // that shoot
    check_gl("upload shooter clusters");
}

// The clusters' ranges with .z, .w: their members' elements as runs of consecutive
// elements (m_cluster_runs, binding 12), which cluster_bins/build/zero.comp walk 256 at a
// time. They walked the member triangles, each triangle's elements 256 at a time: a
// 198 k-triangle room's triangles hold ~20 elements, so every pass over a 340-triangle
// cluster ran 340 nearly empty trips per 8-lane batch (llvmpipe runs a loop for a batch
// while any lane is in it).
void Engine::upload_cluster_ranges() {
    std::vector<glm::ivec4> ranges = m_clusters.ranges;
    std::vector<glm::ivec2> runs, spans;
    for (auto& r : ranges) {
        spans.clear();
        for (int k = r.x; k < r.x + r.y; ++k) {
            const glm::ivec4 info = m_set.tris[size_t(m_clusters.tris[size_t(k)])].info;
            if (info.y > 0) spans.emplace_back(info.x, info.y);
        }
        std::sort(spans.begin(), spans.end(), [](const glm::ivec2& a, const glm::ivec2& b) { return a.x < b.x; });
        r.z = int(runs.size());
        for (const auto& s : spans) {
            if (int(runs.size()) > r.z && runs.back().x + runs.back().y == s.x) runs.back().y += s.y;
            else runs.push_back(s);
        }
        r.w = int(runs.size()) - r.z;
    }
    m_stats.cluster_runs = m_use_clusters ? runs.size() : 0;
    m_cluster_ranges = upload_vector(ranges);
    m_cluster_runs = upload_vector(runs);
}

// After select_triangles.comp: per-cluster sums, then select_max.comp over the clusters
// instead of the triangles (the same arg-max and total, so convergence is unchanged).
void Engine::select_clusters() {
    const int c = int(m_clusters.ranges.size());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m_tri_power.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, m_cluster_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, m_cluster_power.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, m_cluster_best.id());
    glUseProgram(m_cluster_sum.id());
    set_uniform(m_cluster_sum, "u_cluster_count", c);
    GLuint gx = GLuint(std::min(c, 65535)), gy = GLuint((c + int(gx) - 1) / int(gx));
    glDispatchCompute(gx, gy, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (!clusters_split()) {  // one child per parent: the clusters' sums are the parents'
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m_cluster_power.id());
        return;
    }
    const int parents = int(m_clusters.parents.size());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 25, m_parent_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 26, m_parent_power.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 27, m_parent_best.id());
    glUseProgram(m_parent_sum.id());
    set_uniform(m_parent_sum, "u_parent_count", parents);
    gx = GLuint(std::min(parents, 65535));
    gy = GLuint((parents + int(gx) - 1) / int(gx));
    glDispatchCompute(gx, gy, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m_parent_power.id());
}

// Capture (issue 10, open scenes): the share of a cluster's reflected light that lands on the
// scene, from the rays of atlas/cluster_probe.h (both faces block, so a closed scene gets 1
// everywhere). Selection weighs unshot power by it, so in a sun-lit open scene the ground and
// roof, which reflect most of their light into the sky, no longer outrank the interior they
// barely light. (Measuring it again from every shot's map was tried: the map's front-face
// coverage reads a few per cent short in closed rooms, and ranking by that noise cost the
// demo room 17% more iterations to 99%, on top of the measuring.)
void Engine::seed_capture() {
    if (!m_use_clusters || m_clusters.ranges.empty()) return;  // every capture stays 1
    std::vector<float> per_tri(m_set.tris.size(), 1.0f);
    for (size_t t = 0; t < per_tri.size(); ++t) per_tri[t] = m_cluster_capture[size_t(m_clusters.tri_cluster[t])];
    glNamedBufferSubData(m_capture.id(), 0, GLsizeiptr(per_tri.size() * sizeof(float)), per_tri.data());
    check_gl("capture prior");
}

bool Engine::shoot_whole_cluster() const {
    return whole_cluster(m_selection.cluster, m_selection.cluster_tri_power, m_selection.best_power.w);
}

bool Engine::whole_cluster(int parent, float tri_power, float power) const {
    return parent >= 0 && m_clusters.parents[size_t(parent)].z > 1 && tri_power < k_alone_share * power;
}

// Batched selection (gpu/selection_batch.h) after a reduction that chose a whole-cluster
// shot: the next parents that shoot whole.
void Engine::queue_clusters(GLuint power_of, GLuint best_of) {
    const size_t n = m_clusters.parents.size();
    std::vector<glm::vec4> power(n), best(n);
    glGetNamedBufferSubData(power_of, 0, GLsizeiptr(n * sizeof(glm::vec4)), power.data());
    glGetNamedBufferSubData(best_of, 0, GLsizeiptr(n * sizeof(glm::vec4)), best.data());
    for (const int p : batch_after(power, m_selection.cluster, m_selection.best_power.w, [&](int c) {
             return whole_cluster(c, best[size_t(c)].y, power[size_t(c)].w);
         }, unshot_to_target())) {
        Selection q = m_selection;
        q.cluster = p;
        q.best = glm::floatBitsToInt(best[size_t(p)].x);
        q.cluster_tri_power = best[size_t(p)].y;
        q.best_power = power[size_t(p)];
        m_queued.push_back(q);
    }
}

// The next queued whole-cluster shot as the selection; false when the queue is spent.
// The unshot total stays the reduction's (convergence lags by the batch: at most
// k_batch - 1 shots more than needed at the end).
bool Engine::take_queued() {
    if (m_queued.empty()) return false;
    const glm::vec4 total = m_selection.total;
    const double cone = m_selection.cone_unshot;
    m_selection = m_queued.front();
    m_queued.pop_front();
    m_selection.total = total;
    m_selection.cone_unshot = cone;
    return true;
}

// A parent's children shoot one after the other, each from its own map: near what they
// light they are small (atlas/cluster_probe.h), in the open there is one child.
void Engine::shoot_parent(int parent) {
    const glm::ivec4 r = m_clusters.parents[parent];
    begin_shots(r.y);
    for (int c = r.x; c < r.x + r.y; ++c) {
        shoot_cluster(c);
        shot_done();
    }
}

void Engine::take_buried_count() {
    if (m_cluster_flags) {
        GLuint count = 0;
        glGetNamedBufferSubData(m_cluster_flags.id(), sizeof(GLuint), sizeof count, &count);
        m_buried_before += count;
        const GLuint zero = 0;
        glClearNamedBufferSubData(m_cluster_flags.id(), GL_R32UI, sizeof(GLuint), sizeof zero, GL_RED_INTEGER,
                                  GL_UNSIGNED_INT, &zero);
    }
    m_stats.buried_cluster_points = m_buried_before;
}

// One cluster shot, queued on the GPU without a read-back (issue 10: on a hardware GPU each
// read-back stalls the loop until the GPU is idle, and the CPU then issues the next shot
// while the GPU waits). cluster_build.comp makes the shooter, shot_view.comp its
// ShotView, from which the map, the cull, the gather and the apply take the shot; the
// normalisation (shot_scale.comp) decides whether the point was inside an object, and
// cluster_zero.comp then zeroes the members' unshot power or, for an undone shot, leaves it.
// Until this, the shooter and the map's back-face share were read back: two waits per shot.
void Engine::shoot_cluster(int cluster) {
    const ClusterFrame& frame = m_cluster_frames[size_t(cluster)];
    {
        PhaseScope phase(m_timers, Phase::Shooters);
        flush_coarse_of(-1, cluster);  // its members' residuals, read below, zeroed after the shot
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, m_shooters.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, m_cluster_tris.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, m_cluster_runs.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 29, m_sub_discs.id());  // written here, read by the gather
        if (frame.valid) {  // the near field's bins (cluster_zero.comp zeroes the residual after the shot)
            glUseProgram(m_cluster_bins.id());
            set_uniform(m_cluster_bins, "u_cluster", cluster);
            set_uniform(m_cluster_bins, "u_bins", k_sub_bins);
            set_uniform(m_cluster_bins, "u_bin_origin", frame.origin);
            set_uniform(m_cluster_bins, "u_bin_u", frame.u);
            set_uniform(m_cluster_bins, "u_bin_v", frame.v);
            glDispatchCompute(GLuint(k_sub_bins * k_sub_bins), 1, 1);
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        }
        glUseProgram(m_cluster_build.id());
        set_uniform(m_cluster_build, "u_cluster", cluster);
        glDispatchCompute(1, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        write_view_on_gpu(cluster);
    }
    check_gl("build cluster shooter");
    ++m_stats.cluster_shots;
    ElementShot shot;  // near the cluster its sub-discs, beyond it one disc
    shot.gpu_view = true;
    shot.deferred = true;
    shot.skip_cluster = cluster;
    shot.full_map = true;
    if (frame.valid) {
        shot.polygon_range = k_cluster_near;
        shot.sub_discs = true;
    }
    // Shot from one of its member elements: the element nearest the centroid of the power
    // lies on a real surface, but it may lie under something standing on that surface (a
    // floor element under a box, lit through the contact edge: 22 of the box room's 1 014
    // cluster shots saw only the box's inside, their normalisation clamped at half, 1.2% of
    // the room's light lost). A map that shows mostly back faces says so: shot_scale.comp
    // then undoes the shot, and the cluster shoots from its brightest member when next
    // selected (a reduction later, with the same power).
    VisibilityView view;
    view.near_far = {0.0f, far_distance()};
    gather_common(view, -1, &shot);
    normalise_and_apply(true, 0, cluster);  // cluster shots are always normalised, never stored
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, m_cluster_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, m_cluster_runs.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 25, m_cluster_flags.id());
    glUseProgram(m_cluster_zero.id());
    set_uniform(m_cluster_zero, "u_cluster", cluster);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

}  // namespace rb::gpu
