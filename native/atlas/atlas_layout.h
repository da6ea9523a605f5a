// Atlas layout (paper 3): every triangle gets a power-of-two square tile; the triangle is
// mapped into the tile's inner (S-2)x(S-2) texels, one texel of border left for dilation
// (paper 3.1). Each mesh gets pages of its own so that the add-on can write one image per
// object; pages are power-of-two squares of at most Settings::max_page_size.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "core/settings.h"

namespace rb {

struct TriangleTile {
    int page = -1;          // global page index; -1 = skipped (zero area or not finite)
    int x0 = 0, y0 = 0;     // tile origin in page texels
    int size = 0;           // tile edge in texels
    glm::vec2 q[3]{};       // corner positions in page texels (texel centres at i + 0.5)
};

struct AtlasPage {
    int mesh = 0;
    int size = 0;
    int tri_begin = 0, tri_end = 0;  // range in the global triangle order (sorted by page)
};

struct AtlasLayout {
    std::vector<AtlasPage> pages;
    std::vector<std::vector<TriangleTile>> tiles;  // [mesh][triangle]
    size_t skipped = 0;                            // zero-area / non-finite triangles
    // Per mesh: triangles skipped, and how many of them lie so far from the origin (10^4 of
    // their own size and more) that float32 positions cannot resolve them.
    std::vector<size_t> skipped_in_mesh, skipped_far;
};

// True when a triangle without usable area is far from the origin for its size: float32
// keeps ~7 digits, so at 10^4 x its size its vertices are rounded by ~1e-3 of its edges.
bool too_far_to_resolve(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);

// True when the triangle has a usable area (not NaN, area above round-off of its edges).
bool triangle_is_valid(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);

// The texel density (texels per metre) a mesh's tiles are sized from; 0 where they are not
// (its own tile_size, or tiles matched to its normal map).
double tile_density(const Mesh& m, const Settings& settings);

// Tile edge per triangle from Settings::texels_per_metre, normal maps and meshes' own
// tile_size (empty when none of them applies: every tile is Settings::tile_size).
std::vector<std::vector<int>> density_tile_sizes(const Scene& scene, const Settings& settings);

// tile_sizes[mesh][tri]: edge of each tile (power of two); empty = settings.tile_size for all.
AtlasLayout layout_atlas(const Scene& scene, const Settings& settings,
                         const std::vector<std::vector<int>>& tile_sizes = {});

}  // namespace rb
