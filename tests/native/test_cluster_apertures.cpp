// Shooter clusters split at apertures (atlas/cluster_probe.cpp): ground in front of a room's
// wall, the room open to the sky above the ground. With a window in the wall, the ground
// clusters facing it see the room through it from some of their points and not from others:
// they are split (to 1 m cells here). With the wall solid, nothing is: the same geometry,
// the same probe, only the opening differs. A closed room never splits this way (its
// capture is 1: tests/python/test_clusters.py keeps the demo room's cluster count).
#include <gtest/gtest.h>

#include <set>

#include "atlas/cluster_probe.h"
#include "atlas/clusters.h"
#include "element_scenes.h"

namespace {

using rb::test::tri;

// n_u x n_v quads of o + s u + t v; keep(i, j) false leaves quad (i, j) out.
template <class Keep>
void quads(rb::ElementSet& s, glm::vec3 o, glm::vec3 u, glm::vec3 v, int nu, int nv, Keep keep) {
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            if (!keep(i, j)) continue;
            const glm::vec3 a = o + u * (float(i) / nu) + v * (float(j) / nv), b = a + u / float(nu),
                            c = b + v / float(nv), d = a + v / float(nv);
            s.tris.push_back(tri(a, b, c));
            s.tris.push_back(tri(a, c, d));
        }
}

// Ground x 0..8, y -8..0 (first: triangles [0, 512)); a 3 m wall at y = 0 with, when asked,
// a 2 x 1 m window (x 3..5, z 1..2); behind it a 4 m deep room with floor, ceiling and walls.
rb::ElementSet scene(bool window) {
    rb::ElementSet s;
    const auto all = [](int, int) { return true; };
    quads(s, {0, -8, 0}, {8, 0, 0}, {0, 8, 0}, 16, 16, all);
    quads(s, {0, 0, 0}, {8, 0, 0}, {0, 0, 3}, 8, 3, [&](int i, int j) { return !(window && (i == 3 || i == 4) && j == 1); });
    quads(s, {0, 0, 0}, {8, 0, 0}, {0, 4, 0}, 8, 4, all);   // room floor
    quads(s, {0, 0, 3}, {8, 0, 0}, {0, 4, 0}, 8, 4, all);   // ceiling
    quads(s, {0, 4, 0}, {8, 0, 0}, {0, 0, 3}, 8, 3, all);   // back wall
    quads(s, {0, 0, 0}, {0, 4, 0}, {0, 0, 3}, 4, 3, all);   // side walls
    quads(s, {8, 0, 0}, {0, 4, 0}, {0, 0, 3}, 4, 3, all);
    return s;
}

constexpr int k_ground = 512;

// Clusters holding ground triangles, and the largest ground cluster's triangle count.
std::pair<size_t, int> ground_clusters(bool window) {
    const rb::ElementSet s = scene(window);
    // 3 cells along the 12 m extent: 4 m cells, the ground in 2 x 2 of them.
    rb::ClusterProbe p = rb::probe_clusters(s, rb::build_clusters(s, std::vector<bool>(s.tris.size(), false), 3),
                                            std::vector<bool>(s.tris.size(), true), 100.0f, 0);
    std::set<int> ids;
    for (int t = 0; t < k_ground; ++t) ids.insert(p.clusters.tri_cluster[size_t(t)]);
    int largest = 0;
    for (int id : ids) largest = std::max(largest, p.clusters.ranges[size_t(id)].y);
    return {ids.size(), largest};
}

}  // namespace

TEST(ClusterApertures, GroundBeforeAWindowSplitsAndBeforeASolidWallDoesNot) {
    const auto [solid, solid_largest] = ground_clusters(false);
    const auto [open, open_largest] = ground_clusters(true);
    EXPECT_EQ(solid, 4u) << "a solid wall split the ground";
    EXPECT_EQ(solid_largest, 128);  // 4 x 4 m of 0.5 m quads
    EXPECT_GT(open, solid) << "the ground before the window was not split";
    EXPECT_LE(open_largest, 128);
    // Split at most twice (4 m -> 1 m cells: 8 triangles each), and only near the window:
    // the far row of ground cells (y -8..-4) keeps its 4 m clusters.
    const rb::ElementSet s = scene(true);
    rb::ClusterProbe p = rb::probe_clusters(s, rb::build_clusters(s, std::vector<bool>(s.tris.size(), false), 3),
                                            std::vector<bool>(s.tris.size(), true), 100.0f, 0);
    for (int t = 0; t < k_ground; ++t)
        EXPECT_GE(p.clusters.ranges[size_t(p.clusters.tri_cluster[size_t(t)])].y, 8) << "triangle " << t;
    EXPECT_EQ(p.clusters.ranges[size_t(p.clusters.tri_cluster[0])].y, 128) << "a far ground cell was split";
}
