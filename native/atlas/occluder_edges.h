// Which triangle continues each triangle's surface across each of its edges, in world space
// and across meshes (two walls of two objects meeting at a corner count). The lamp and sun
// shots' ray test (gather.comp ray_blocked) walks over it: a map texel shows one triangle,
// but a receiver's ray may cross the one next to it, which no texel centre near it shows (a
// thin wedge at a vertex of a wall seen at a grazing angle: 1% of a closed room's floor lit
// under a sun with the shown triangles alone).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/elements.h"

namespace rb {

// Per global triangle, per edge k (corner k -> k + 1): the triangle sharing both its end
// points (positions equal to ~1e-6 of the scene's extent), or -1. Where more than two share
// an edge (a fin on a wall), the first other one; w is unused (-1).
std::vector<glm::ivec4> occluder_edges(const std::vector<GpuTri>& tris);

}  // namespace rb
