// The region check at the shot target (Settings::region_check, core/region_error.h).
//
// A target shot fraction bounds the light still unshot, not where it will land. In a sun-lit
// house on a 40 m ground (tests/python/open_house.py, 11 k triangles) the interior holds
// under 1% of the power: at 99.25% shot its floor and ceiling were 10% and 19% darker than
// Cycles, at 98% (Balanced) more. So at the target every shooter cluster gathers what the
// clusters its probe rays reached still hold (one pass over the elements on the GPU, 2 vec4
// per cluster read back), and where a region is further off than the target allows, what
// may stay unshot is halved and the solve goes on.
#include <algorithm>
#include <cstdio>
#include <string>

#include "core/luminance.h"
#include "gpu/buffer_io.h"
#include "gpu/engine.h"
#include "gpu/shader_library.h"

namespace rb::gpu {

namespace {

// A region may be this many times the target's unshot share off (1 - target). In closed
// rooms the worst 2% of the area reads about twice the mean estimate, which itself follows
// the true deficit (box-grid room, 10 k triangles, no ambient term, at 98.6% shot: worst
// 3.8%, mean 1.6%, measured bias -1.6%): the check leaves them stopping where they did. The
// sun-lit house's interior read 31% at 99.25% shot.
constexpr double k_region_allowance = 4.0;
// The worst error that clusters holding this share of the lit area reach together: one
// cluster's 64 probe rays alone do not decide (~12% noise).
constexpr double k_worst_region_share = 0.02;
// Halvings of the unshot share at most (98% -> 99.97%): the 64-ray estimate is noisy at its
// low end, and a region that never gets light must not hold a bake forever.
constexpr int k_region_raises = 6;

}  // namespace

void Engine::build_region_buffers() {
    const size_t k = m_clusters.ranges.size();
    m_cluster_emits.assign(k, false);
    for (size_t c = 0; c < k; ++c) {
        const glm::ivec4 r = m_clusters.ranges[c];
        for (int i = r.x; i < r.x + r.y; ++i) {
            const TriangleRef t = m_set.tri_refs[size_t(m_clusters.tris[size_t(i)])];
            if (emits(m_scene.meshes[t.mesh].emission[t.triangle])) m_cluster_emits[c] = true;
        }
    }
    m_regions = make_buffer(GLsizeiptr(2 * std::max<size_t>(k, 1) * sizeof(glm::vec4)), nullptr);
}

std::vector<RegionError> Engine::regions_now(std::vector<RegionSums> sums) const {
    for (size_t c = 0; c < sums.size() && c < m_cluster_emits.size(); ++c)
        if (m_cluster_emits[c]) sums[c].lit_area = sums[c].shown = 0.0;  // a lamp's lightmap misses nothing
    const double amb = m_settings.ambient ? luminance(ambient()) : 0.0;
    return region_errors(sums, m_sight_first, m_sight, m_sight_rays, amb);
}

double Engine::region_error_now() {
    const size_t k = m_clusters.ranges.size();
    if (m_sight_rays <= 0 || k == 0) return 0.0;
    flush_coarse(true);  // the light the coarse receivers hold is the elements' (its own phase)
    PhaseScope phase(m_timers, Phase::Select);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);  // the last shot's writes, whichever pass made them
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m_irradiance.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, m_cluster_runs.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 30, m_regions.id());  // the gather binds its own 30 again
    glUseProgram(m_region_sums.id());
    for (size_t first = 0; first < k; first += 65535) {
        set_uniform(m_region_sums, "u_first", int(first));
        glDispatchCompute(GLuint(std::min<size_t>(k - first, 65535)), 1, 1);
    }
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    const auto v = read_buffer<glm::vec4>(m_regions.id(), 2 * k);
    ++m_stats.readbacks;
    std::vector<RegionSums> sums(k);
    for (size_t c = 0; c < k; ++c) {
        const glm::vec4 a = v[2 * c], b = v[2 * c + 1];
        sums[c] = {a.x, a.y, a.z, a.x, a.w, glm::dvec3(b)};
    }
    return worst_region_error(regions_now(std::move(sums)), k_worst_region_share);
}

bool Engine::converged() {
    if (convergence() < m_shot_target) return false;
    if (!m_settings.region_check || m_sight_rays <= 0 || m_region_raises >= k_region_raises) return true;
    if (m_region_checked_at != m_iterations) {  // else nothing was shot since: the answer stands
        m_region_checked_at = m_iterations;
        const double err = region_error_now();
        m_stats.region_checks.emplace_back(convergence(), err);
        m_region_passed = err <= k_region_allowance * (1.0 - m_settings.target_convergence);
        // Raised past where the solve stands (a batch may have shot past the old target).
        while (!m_region_passed && m_region_raises < k_region_raises && convergence() >= m_shot_target) {
            ++m_region_raises;
            m_shot_target = 1.0 - 0.5 * (1.0 - m_shot_target);
        }
        m_stats.shot_target = m_shot_target;
    }
    return m_region_passed || convergence() >= m_shot_target;
}

double Engine::final_region_error(const std::vector<RegionSums>& sums) {
    m_stats.regions = regions_now(sums);
    const double worst = worst_region_error(m_stats.regions, k_worst_region_share);
    // The report's effects line: whether the check held the bake past its target, and why.
    const double allowed = k_region_allowance * (1.0 - m_settings.target_convergence);
    auto pc = [](double v, int digits) {
        char b[32];
        std::snprintf(b, sizeof b, "%.*f%%", digits, 100.0 * v);
        return std::string(b);
    };
    for (auto& e : m_stats.effects) {
        if (e.name != "region_check" || !m_settings.region_check) continue;
        const auto& c = m_stats.region_checks;
        e.on = m_region_raises > 0;
        if (m_sight_rays <= 0) e.reason = "no clusters to check";
        else if (c.empty()) e.reason = "the bake stopped before its target";
        else if (!e.on) e.reason = "the worst-lit regions read " + pc(c.front().second, 1) + " at the target, within the " +
                                   pc(allowed, 0) + " allowed";
        else e.reason = "the worst-lit regions read " + pc(c.front().second, 0) + " at the target (" + pc(allowed, 0) +
                        " allowed): target raised to " + pc(m_shot_target, 2) + " in " + std::to_string(c.size()) +
                        " checks, " + pc(worst, 1) + " at the end";
    }
    return worst;
}

}  // namespace rb::gpu
