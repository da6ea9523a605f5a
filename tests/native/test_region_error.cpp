// The error still to come, region by region (core/region_error.h), and the probe's sight it
// is gathered over (atlas/cluster_probe.h): a hand-worked two-cluster case, the worst-region
// share, and the sight of a closed box (every ray reaches a lit face of another cluster)
// against an open plane's (none).
#include <gtest/gtest.h>

#include "atlas/cluster_probe.h"
#include "atlas/clusters.h"
#include "core/region_error.h"
#include "element_scenes.h"

namespace {

using rb::test::tri;

TEST(RegionError, GathersWhatTheReachedClustersHoldReReflected) {
    // Cluster 0: 2 m², 4 W unshot (ΔB = 2 W/m²), ρ 0.5. Cluster 1: 1 m² with 1 W/m² so far;
    // 32 of its 64 rays reach cluster 0: E = 0.5 x 2 = 1 W/m², R = 1 / (1 - 0.5 x 0.5) = 4/3.
    std::vector<rb::RegionSums> sums(2);
    sums[0] = {2.0, 4.0, 0.0, 2.0, 1.0, glm::dvec3(0.0)};
    sums[1] = {1.0, 0.0, 1.0, 1.0, 0.5, glm::dvec3(0.0, 0.0, 3.0)};
    const std::vector<int> first{0, 0, 1};
    const std::vector<glm::ivec2> sight{{0, 32}};
    auto r = rb::region_errors(sums, first, sight, 64, 0.0);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NEAR(r[1].error, (4.0 / 3.0) / (1.0 + 4.0 / 3.0), 1e-12);  // missing / (so far + missing)
    EXPECT_NEAR(r[1].centre.z, 3.0, 1e-12);
    EXPECT_EQ(r[0].error, 0.0);  // it reaches nothing that holds light
    // An ambient term of 1/3 W/m² in the lightmap already stands in for a quarter of it.
    r = rb::region_errors(sums, first, sight, 64, 1.0 / 3.0);
    EXPECT_NEAR(r[1].error, 1.0 / (7.0 / 3.0), 1e-12);
    // Nothing so far and light to come: all of it is missing.
    sums[1].shown = 0.0;
    EXPECT_NEAR(rb::region_errors(sums, first, sight, 64, 0.0)[1].error, 1.0, 1e-12);
}

TEST(RegionError, TheWorstCountsOnlyWhereItHoldsTheShare) {
    std::vector<rb::RegionError> r{{0.5, 1.0, {}}, {0.1, 99.0, {}}};
    EXPECT_DOUBLE_EQ(rb::worst_region_error(r, 0.01), 0.5);  // 1 m² of 100 is 1%
    EXPECT_DOUBLE_EQ(rb::worst_region_error(r, 0.02), 0.1);  // not 2%: the next region decides
    EXPECT_DOUBLE_EQ(rb::worst_region_error({}, 0.02), 0.0);
}

// n x n quads of o + s u + t v, facing u x v.
void quads(rb::ElementSet& s, glm::vec3 o, glm::vec3 u, glm::vec3 v, int n) {
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const glm::vec3 a = o + u * (float(i) / n) + v * (float(j) / n), b = a + u / float(n),
                            c = b + v / float(n), d = a + v / float(n);
            s.tris.push_back(tri(a, b, c));
            s.tris.push_back(tri(a, c, d));
        }
}

rb::ClusterProbe probe(const rb::ElementSet& s) {
    return rb::probe_clusters(s, rb::build_clusters(s, std::vector<bool>(s.tris.size(), false), 1),
                              std::vector<bool>(s.tris.size(), true), 100.0f, 0);
}

TEST(RegionError, ACubesClustersReachTheOtherFacesWithEveryRay) {
    rb::ElementSet s;  // a unit cube, every face facing in
    quads(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 4);  // floor, +z
    quads(s, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 4);  // ceiling, -z
    quads(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 4);  // y = 0, +y
    quads(s, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, 4);  // y = 1, -y
    quads(s, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 4);  // x = 0, +x
    quads(s, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}, 4);  // x = 1, -x
    const rb::ClusterProbe p = probe(s);
    ASSERT_EQ(p.clusters.ranges.size(), 6u);
    ASSERT_EQ(p.sight_first.size(), 7u);
    for (size_t c = 0; c < 6; ++c) {
        int rays = 0;
        for (int i = p.sight_first[c]; i < p.sight_first[c + 1]; ++i) {
            EXPECT_NE(p.sight[size_t(i)].x, int(c));  // a flat face never sees itself
            rays += p.sight[size_t(i)].y;
        }
        EXPECT_EQ(rays, p.rays) << "cluster " << c;
        EXPECT_GE(p.sight_first[c + 1] - p.sight_first[c], 4);  // the opposite face and the sides
    }
}

TEST(RegionError, AnOpenPlaneReachesNothing) {
    rb::ElementSet s;
    quads(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 8);
    const rb::ClusterProbe p = probe(s);
    ASSERT_FALSE(p.clusters.ranges.empty());
    EXPECT_TRUE(p.sight.empty());
    // Facing its back, a second plane above it is reached by no ray: surfaces are one-sided.
    quads(s, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 8);
    EXPECT_TRUE(probe(s).sight.empty());
}

}  // namespace
