// Capture prior (issue 10, open scenes): before a cluster has shot, how much of its
// reflected light will land on the scene at all, estimated by casting cosine-distributed
// rays from points on its triangles against the whole scene. The GPU measures the exact
// share from each shot's visibility map afterwards (engine_capture.cpp); this estimate only
// decides the order of the first shots, so that in a sun-lit open scene the interior is
// shot before the ground and roof that reflect mostly into the sky.
#pragma once

#include <vector>

#include "atlas/clusters.h"
#include "atlas/elements.h"

namespace rb {

// Per cluster: the share of `rays` cosine-distributed rays from its triangles (area-
// weighted points) that hit any triangle within `far` (both faces block), in [0.02, 1].
std::vector<float> cluster_capture_prior(const ElementSet& set, const ClusterSet& clusters, float far,
                                         int rays = 64);

}  // namespace rb
