#include "atlas/receiver_levels.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace rb {
namespace {

constexpr int k_max_level = 4;  // Settings::validate's bound for receiver_level
// At most one level coarser than receiver_level: a block's single value is a step at its
// edges. Box-grid room at 13.5 k triangles (boxes' texels 1/5 of the room's), boxes against
// the per-texel gather: fixed level 1.05% RMS, one level coarser 1.14%, up to one block per
// tile (level 3) 1.52% (1.2% where the fixed level reads 0.6%: every triangle's one value
// steps at its edges), for solves of 25.7 / 20.0 / 17.7 s.
constexpr int k_max_coarsening = 1;

}  // namespace

std::vector<ReceiverTile> receiver_tiles(const Scene& scene, const AtlasLayout& layout) {
    std::vector<ReceiverTile> out;
    for (size_t m = 0; m < layout.tiles.size(); ++m)
        for (size_t i = 0; i < layout.tiles[m].size(); ++i) {
            const TriangleTile& t = layout.tiles[m][i];
            if (t.page < 0) continue;
            const Mesh& mesh = scene.meshes[m];
            const glm::uvec3 v = mesh.triangles[i];
            const glm::dvec3 p0(mesh.positions[v.x]), p1(mesh.positions[v.y]), p2(mesh.positions[v.z]);
            const glm::dvec2 q0(t.q[0]), q1(t.q[1]), q2(t.q[2]);
            const double area = 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
            // The tile map is affine: a texel's world area is the triangle's over its texels.
            const double texels = 0.5 * std::fabs((q1 - q0).x * (q2 - q0).y - (q1 - q0).y * (q2 - q0).x);
            out.push_back({int(m), int(i), area, texels > 0.0 ? std::sqrt(area / texels) : 0.0, t.size});
        }
    return out;
}

std::vector<int> receiver_levels(const std::vector<ReceiverTile>& tiles, const Scene& scene, const Settings& settings) {
    const int base = settings.receiver_level;
    std::vector<int> out(tiles.size(), base);
    if (!settings.receiver_world_size) return out;
    // Fixed tiles: the area-weighted median texel edge (half their area has texels no larger).
    std::vector<std::pair<double, double>> fixed;  // texel edge, area
    double fixed_area = 0.0;
    for (const auto& t : tiles)
        if (tile_density(scene.meshes[size_t(t.mesh)], settings) <= 0.0 && t.texel > 0.0 && t.area > 0.0) {
            fixed.emplace_back(t.texel, t.area);
            fixed_area += t.area;
        }
    double fixed_nominal = 0.0;
    if (!fixed.empty()) {
        std::sort(fixed.begin(), fixed.end());
        double below = 0.0;
        for (const auto& [texel, area] : fixed) {
            below += area;
            fixed_nominal = texel;
            if (below >= 0.5 * fixed_area) break;
        }
    }
    for (size_t i = 0; i < tiles.size(); ++i) {
        const ReceiverTile& t = tiles[i];
        const Mesh& mesh = scene.meshes[size_t(t.mesh)];
        if (mesh.has_normal_map() || !(t.texel > 0.0)) continue;
        const double d = tile_density(mesh, settings);
        const double nominal = d > 0.0 ? 1.0 / d : fixed_nominal;
        // The edge a level-`base` block has at the nominal texel; 1% over it for round-off
        // (a triangle of the nominal's shape at half its size ties the next level).
        const double block = std::ldexp(nominal, base) * 1.01;
        int k = base;
        while (k < k_max_level && k < base + k_max_coarsening && (t.size >> (k + 1)) >= 1 &&
               std::ldexp(t.texel, k + 1) <= block)
            ++k;
        out[i] = k;
    }
    return out;
}

}  // namespace rb
