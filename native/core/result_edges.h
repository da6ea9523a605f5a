// Where a mesh's surface continues smoothly from one triangle into the next (issue 13:
// seams). Each triangle's light is its own tile's, so at a shared edge the two sides'
// reconstructions differ (a point-lit floor at 16-texel tiles: 2.2% mean, 6.7% largest jump),
// and a lightmap made from them shows every triangle edge. Result::sample(seamless) blends
// the two across such an edge.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"
#include "core/scene.h"

namespace rb {

// Per mesh, per triangle, per edge k (corner k -> k + 1): 3 * neighbour + its edge, or -1.
// An edge counts where exactly two baked triangles of the mesh share it (by vertex index,
// opposite directions) and the surface is smooth across it: the triangles are coplanar, or
// their shading normals agree at both ends (a smooth-shaded sphere). A crease (a box's edge,
// flat-shaded facets) keeps its discontinuity: the light there really changes.
std::vector<std::vector<glm::ivec3>> smooth_edges(const Scene& scene, const AtlasLayout& layout);

}  // namespace rb
