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

// The texel density a mesh's tiles were sized from (atlas_layout.cpp density_tile_sizes), 0
// where its tiles are fixed.
double mesh_density(const Mesh& m, const Settings& s) {
    if (m.tile_size > 0 || (s.match_normal_maps && m.has_normal_map())) return 0.0;
    return m.texels_per_metre > 0.0 ? m.texels_per_metre : s.texels_per_metre;
}

}  // namespace

std::vector<int> receiver_levels(const std::vector<ReceiverTile>& tiles, const Scene& scene, const Settings& settings) {
    const int base = settings.receiver_level;
    std::vector<int> out(tiles.size(), base);
    if (!settings.receiver_world_size) return out;
    // Fixed tiles: the area-weighted median texel edge (half their area has texels no larger).
    std::vector<std::pair<double, double>> fixed;  // texel edge, area
    double fixed_area = 0.0;
    for (const auto& t : tiles)
        if (mesh_density(scene.meshes[size_t(t.mesh)], settings) <= 0.0 && t.texel > 0.0 && t.area > 0.0) {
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
        const double d = mesh_density(mesh, settings);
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
