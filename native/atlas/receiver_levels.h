// Receiver hierarchy (issue 10): which mip level of its tile each triangle gathers reflected
// light at. A fixed level (Settings::receiver_level) ties the coarse block to a texel count,
// so where tiles are finer than the scene needs - small triangles raised to the smallest
// tile, a triangle's tile rounded up to a power of two - blocks are small in the world and
// the gather runs over more coarse receivers than the light's smoothness asks for. With
// Settings::receiver_world_size the block's world size is held instead: each triangle gathers
// at the coarsest level, at most one above receiver_level, whose block edge stays within
// 2^receiver_level nominal texels of its mesh (1 / texel density; with fixed tiles, the
// scene's area-weighted median texel edge).
#pragma once

#include <vector>

#include "atlas/atlas_layout.h"
#include "core/scene.h"
#include "core/settings.h"

namespace rb {

struct ReceiverTile {
    int mesh = 0, triangle = 0;
    double area = 0.0;   // the triangle's world area (m²)
    double texel = 0.0;  // world edge of one of its texels: sqrt(texel area)
    int size = 0;        // tile edge in texels
};

// One per placed tile of the layout, mesh by mesh (what the engine and rb.estimate_memory
// both read, so they count the same blocks).
std::vector<ReceiverTile> receiver_tiles(const Scene& scene, const AtlasLayout& layout);

// Per tile, the level its coarse receivers are built at (receiver_level or one above,
// <= 4, at least one block per tile). Normal-mapped meshes keep receiver_level: their texels' own
// normals are what the map is for.
std::vector<int> receiver_levels(const std::vector<ReceiverTile>& tiles, const Scene& scene, const Settings& settings);

}  // namespace rb
