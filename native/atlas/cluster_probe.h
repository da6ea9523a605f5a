// Shooter clusters, second step (issue 10): rays cast from every cluster against the whole
// scene (cosine-distributed, from area-weighted points on its triangles) say three things
// before anything is shot:
// - how near the surfaces it lights are: a cluster shoots from one point as one disc, which
//   is only right for receivers a few cluster radii away; where the nearest few of its
//   rays end closer than two radii (a ground patch in front of a window, a floor around a
//   box), it is split into the 8 half-size cells of its grid cell, up to 3 times, so
//   clusters are small near geometry and large in the open (up to cluster_splits times);
// - whether its members share their view: where its light escapes and the surfaces one
//   member point reaches are hidden from another (the ground outside a window), it is split
//   up to twice whatever cluster_splits says (cluster_probe.cpp, "Apertures");
// - its capture: the share of its reflected light that lands on the scene at all, which
//   ranks its shots (Engine::seed_capture);
// - its sight: which clusters its rays reach on their lit side, so what light still to be
//   shot will reach it (core/region_error.h).
#pragma once

#include <vector>

#include "atlas/clusters.h"
#include "atlas/elements.h"

namespace rb {

struct ClusterProbe {
    ClusterSet clusters;          // refined
    std::vector<float> capture;   // per refined cluster, in [0.02, 1]
    int splits = 0;               // clusters split
    // Per refined cluster c, sight[sight_first[c] .. sight_first[c + 1]) = (cluster reached
    // on its front face, rays that did), of `rays` cast from c.
    std::vector<int> sight_first;
    std::vector<glm::ivec2> sight;
    int rays = 0;
};

// occludes: per global triangle, whether it blocks rays (false: a calculation surface).
ClusterProbe probe_clusters(const ElementSet& set, ClusterSet clusters, const std::vector<bool>& occludes, float far,
                            int max_splits = 3, int rays = 64);

}  // namespace rb
