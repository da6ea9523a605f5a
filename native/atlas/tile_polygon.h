// Exact pieces of a triangle in its tile: a texel (or a block of texels) clipped to the
// triangle. Texel coverage gives element areas; the clipped block is the surface a shooter
// block really emits from, for exact near-field form factors (gather.comp).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"
#include "atlas/elements.h"

namespace rb {

// The square [origin, origin + size]^2 in page texels clipped to the tile's triangle
// (convex, counter-clockwise as the triangle is, empty when they do not overlap).
std::vector<glm::dvec2> square_in_triangle(const TriangleTile& tile, glm::dvec2 origin, double size);

// polygon_area(square_in_triangle(...)) without allocating (element areas of every texel).
double square_coverage(const TriangleTile& tile, glm::dvec2 origin, double size);

// Area (texels^2) of the polygon.
double polygon_area(const std::vector<glm::dvec2>& poly);

// World-space outline of the shooting block (2^level texels square, at most the tile) that
// holds page texel `texel`, clipped to the triangle: at most 7 vertices.
std::vector<glm::dvec3> block_polygon(const TriangleTile& tile, const GpuTri& tri, glm::ivec2 texel, int level);

}  // namespace rb
