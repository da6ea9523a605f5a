// Refinement at the shadow boundaries of direct light, decided before the atlas is laid out
// (paper 4). The paper decides before each shooter's first shot; lamps, suns and area
// lights are known from the start and shoot first, so deciding for all of them at once
// gives their edges the same levels without re-building the atlas during the solve: that
// re-build read every element back beside a second set of buffers, which took the peak
// memory of the 50 k-triangle box-grid room from 391 to 646 MB.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/errors.h"
#include "core/luminance.h"
#include "gpu/buffer_io.h"
#include "gpu/engine.h"

namespace rb::gpu {
namespace {

// Views from an area light's triangles, at most this many per mesh, spread over its
// triangles: a finely tessellated panel casts the edges its sampled points see.
constexpr size_t k_area_light_views = 64;

}  // namespace

bool Engine::refine_for_direct_light(const AtlasLayout& base_layout) {
    const auto t0 = std::chrono::steady_clock::now();
    AtlasLayout layout = base_layout;  // order_triangles notes each page's triangle range in it
    const ElementSet order = order_triangles(m_scene, layout);
    const size_t n = order.tri_refs.size();
    if (n == 0) return false;
    std::vector<GpuTri> tris(n);
    std::vector<double> power(n, 0.0);  // each triangle's emitted power, luminance-weighted
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    std::vector<bool> occludes(n);
    double total = 0.0;  // all direct light: the share a shooter needs is of it (refines_for)
    for (size_t g = 0; g < n; ++g) {
        const auto [m, t] = order.tri_refs[g];
        const Mesh& mesh = m_scene.meshes[size_t(m)];
        for (int c = 0; c < 3; ++c) {
            const glm::vec3 p = mesh.positions[mesh.triangles[size_t(t)][c]];
            tris[g].p[c] = glm::vec4(p, 1.0f);
            lo = glm::min(lo, glm::dvec3(p));
            hi = glm::max(hi, glm::dvec3(p));
        }
        occludes[g] = !order.passive[g];
        if (!order.passive[g] && size_t(t) < mesh.emission.size())
            power[g] = luminance(mesh.emission[size_t(t)]) * mesh.triangle_area(size_t(t));
        total += power[g];
    }
    std::vector<Emitter> emitters = collect_emitters(m_scene, m_settings);
    for (const auto& e : emitters)
        if (e.kind == Emitter::Kind::Point) {
            lo = glm::min(lo, glm::dvec3(e.position));
            hi = glm::max(hi, glm::dvec3(e.position));
        }
    // Provisional bounds for the views' depth range and the sun's map (the elements set them
    // again as they are made).
    m_bounds_min = lo;
    m_bounds_max = hi;
    const double radius = 0.5 * glm::length(hi - lo);
    for (auto& e : emitters) {
        if (e.kind == Emitter::Kind::Directional) e.power = directional_power_bound(e, radius);
        if (!e.sky) total += e.power;
    }
    struct Look {
        VisibilityView view;
        bool light_shot;
        float extent = 0.0f;  // an area light's size across (m): its penumbrae are measured
    };
    std::vector<Look> looks;
    // The sky's directions together cast soft light: no one direction's edge is refined.
    for (const auto& e : emitters)
        if (!e.sky && refines_for(e.power, total))
            for (const auto& v : emitter_views(e)) looks.push_back({v, true});
    std::vector<std::vector<size_t>> lamp_tris(m_scene.meshes.size());
    for (size_t g = 0; g < n; ++g)
        if (!order.passive[g] && area_light_triangle(order.tri_refs[g]) && refines_for(power[g], total))
            lamp_tris[size_t(order.tri_refs[g].mesh)].push_back(g);
    for (const auto& list : lamp_tris) {
        if (list.empty()) continue;
        const size_t step = (list.size() + k_area_light_views - 1) / k_area_light_views;
        // Its size across: area over its bounding box's diagonal (a w x h panel, w >= h: about
        // h, the narrower side, whose penumbrae are the sharpest).
        double area = 0.0;
        glm::dvec3 a_lo(std::numeric_limits<double>::max()), a_hi(-std::numeric_limits<double>::max());
        for (size_t g : list) {
            const auto [m, t] = order.tri_refs[g];
            area += m_scene.meshes[size_t(m)].triangle_area(size_t(t));
            for (int c = 0; c < 3; ++c) {
                a_lo = glm::min(a_lo, glm::dvec3(tris[g].p[c]));
                a_hi = glm::max(a_hi, glm::dvec3(tris[g].p[c]));
            }
        }
        const float extent = float(area / std::max(glm::length(a_hi - a_lo), 1e-12));
        for (size_t i = 0; i < list.size(); i += std::max<size_t>(step, 1)) {
            // From the triangle's centre along its normal (the shooter is small against the scene).
            const GpuTri& tri = tris[list[i]];
            const glm::vec3 a(tri.p[0]), b(tri.p[1]), c(tri.p[2]);
            VisibilityView v;
            v.origin = (a + b + c) / 3.0f;
            v.frame_t = frame_from_normal(glm::normalize(glm::cross(b - a, c - a)));
            v.near_far = {0.0f, far_distance()};
            looks.push_back({v, false, extent});
        }
    }
    if (looks.empty()) return false;
    const Buffer tri_buffer = upload_vector(tris, 0);
    const OccluderRuns occluders = occluder_runs(occludes);
    // Each triangle's texel edge (m): its longest edge over that edge's length in its tile;
    // needed only where an area light's penumbrae are measured against it.
    std::vector<float> texel;
    if (std::any_of(looks.begin(), looks.end(), [](const Look& l) { return l.extent > 0.0f; })) {
        texel.assign(n, 0.0f);
        for (size_t g = 0; g < n; ++g) {
            const auto [m, t] = order.tri_refs[g];
            const TriangleTile& tile = base_layout.tiles[size_t(m)][size_t(t)];
            float longest = 0.0f;
            for (int c = 0; c < 3; ++c) {
                const float world = glm::length(glm::vec3(tris[g].p[(c + 1) % 3] - tris[g].p[c]));
                if (world > longest) {
                    longest = world;
                    texel[g] = world / std::max(glm::length(tile.q[(c + 1) % 3] - tile.q[c]), 1e-6f);
                }
            }
        }
    }
    std::vector<char> flag(n, 0), wide(n, 0);
    for (const auto& look : looks)
        m_detector->mark_boundaries(look.view, tri_buffer.id(), occluders, m_settings, look.light_shot, flag,
                                    look.extent, texel.empty() ? nullptr : &texel, &wide);
    std::vector<TriangleRef> flagged;
    m_stats.penumbra_resolved = 0;
    for (size_t g = 0; g < n; ++g) {
        if (flag[g]) flagged.push_back(order.tri_refs[g]);
        m_stats.penumbra_resolved += !flag[g] && wide[g];
    }
    drop_capped(flagged);
    // The triangle itself is not split (its tile is), so each level's test would flag the same
    // triangles again: every level at once.
    bool raised = false;
    for (int level = 0; level < m_settings.subdivision_levels && !flagged.empty(); ++level) {
        if (refine_levels(m_scene, flagged, m_settings.subdivision_levels, m_levels) == 0) break;
        raised = true;
    }
    check_gl("shadow boundaries of direct light");
    m_stats.subdivision_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return raised;
}

}  // namespace rb::gpu
