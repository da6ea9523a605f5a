// A shooter cluster's frame in its mean plane (issue 10), for the near field of its shot.
// A cluster shot is one disc from one point (gpu/engine_clusters.cpp), right only a few
// cluster sizes away: receivers beside a wall cluster (the ceiling along the walls) read the
// disc term's near-field error, which set the clustered solves' 3.8% RMS floor. Within the
// near range the gather sums k_sub_bins² smaller discs instead, one per cell of this frame,
// each with the unshot power its cell holds (cluster_bins.comp bins it per shot): their
// geometry and the spread of their light over the cluster, which is rarely uniform (a wall
// darker under the ceiling than mid-height, a floor in a wall's shadow beside it).
#pragma once

#include <glm/glm.hpp>

#include "atlas/clusters.h"
#include "atlas/elements.h"

namespace rb {

constexpr int k_sub_bins = 4;  // per axis: 16 sub-discs (gather.comp's sub_discs)
static_assert(k_sub_bins * k_sub_bins == 16, "cluster_bins.comp and gather.comp hold 16 sub-discs (vec4[32])");

struct ClusterFrame {
    // A member point p lies in cell floor(k_sub_bins * (dot(p - origin, u), dot(p - origin, v))).
    glm::vec3 origin{0.0f};
    glm::vec3 u{0.0f}, v{0.0f};  // the plane's axes over the members' extent along each
    bool valid = false;          // false: no area (the cluster shoots as one disc throughout)
};

ClusterFrame cluster_frame(const ElementSet& set, const ClusterSet& clusters, int c);

}  // namespace rb
