// Shooter clusters (issue 10): groups of nearly coplanar triangles in one cell of a grid
// over the scene, shot as one element when their unshot power is spread over many small
// triangles. Light from reflecting surfaces is smooth and receivers beyond a cell see a
// cluster as one patch, so the number of shots to a given error follows the number of
// clusters, not the number of triangles (hierarchical/clustered radiosity, Smits et al.
// 1994; Sillion 1995), while emitters and lone bright triangles keep the paper's
// per-triangle, per-block shots.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/elements.h"

namespace rb {

struct ClusterSet {
    std::vector<int> tris;            // global triangle indices, grouped by cluster
    std::vector<glm::ivec4> ranges;   // per cluster: first index into tris, count, -, -
    std::vector<int> tri_cluster;     // per global triangle: its cluster
    // Per parent (a cluster before cluster_probe.cpp split it): first child cluster, count,
    // triangles; children are contiguous. build_clusters makes one parent per cluster.
    std::vector<glm::ivec4> parents;
    glm::dvec3 origin{0.0};           // the grid's corner and cell edge (cluster_probe.cpp
    double cell = 1.0;                // splits cells of it in halves)
};

// cells: grid cells along the longest extent of the triangles' bounding box (cubic cells
// of that edge, `cell` below). Triangles share a cluster when their centroids fall in
// the same cell, their normals in the same of 24 direction bins (cube face x quadrant, so
// normals within a cluster are less than ~70° apart), and their planes within cell/8 of
// each other along that normal (a box top never joins the floor beside it). Triangles
// flagged `alone` (emissive ones: direct light keeps its full resolution; calculation
// surfaces, which never hold power) stay alone.
ClusterSet build_clusters(const ElementSet& set, const std::vector<bool>& alone, int cells);

}  // namespace rb
