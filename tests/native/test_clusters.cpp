// Shooter clusters (atlas/clusters.h): every triangle in exactly one cluster; coplanar
// triangles of one cell together; a box top, a wall, a face turned the other way and an
// emitter never join the floor.
#include <gtest/gtest.h>

#include <set>

#include "atlas/cluster_frame.h"
#include "atlas/clusters.h"
#include "element_scenes.h"

namespace {

using rb::test::tri;

// A 2 x 2 m floor of 8 x 8 quads facing +Z (128 triangles), then a box top 0.2 m above it,
// a wall, the floor's first triangle turned over, and an emissive floor triangle.
rb::ElementSet scene() {
    rb::ElementSet s;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
            glm::vec3 a(0.25f * i, 0.25f * j, 0.0f), b = a + glm::vec3(0.25f, 0, 0), c = a + glm::vec3(0.25f, 0.25f, 0),
                      d = a + glm::vec3(0, 0.25f, 0);
            s.tris.push_back(tri(a, b, c));
            s.tris.push_back(tri(a, c, d));
        }
    s.tris.push_back(tri({0.1f, 0.1f, 0.2f}, {0.3f, 0.1f, 0.2f}, {0.3f, 0.3f, 0.2f}));  // 128: box top
    s.tris.push_back(tri({0.1f, 0.1f, 0.0f}, {0.1f, 0.3f, 0.0f}, {0.1f, 0.3f, 0.2f}));  // 129: wall (-X)
    s.tris.push_back(tri({0.0f, 0.0f, 0.0f}, {0.25f, 0.25f, 0.0f}, {0.25f, 0.0f, 0.0f}));  // 130: facing -Z
    s.tris.push_back(tri({0.5f, 0.5f, 0.0f}, {0.6f, 0.5f, 0.0f}, {0.6f, 0.6f, 0.0f}));  // 131: emissive
    return s;
}

}  // namespace

TEST(Clusters, PartitionAndGrouping) {
    const rb::ElementSet s = scene();
    std::vector<bool> emissive(s.tris.size(), false);
    emissive[131] = true;
    const rb::ClusterSet c = rb::build_clusters(s, emissive, 2);  // 1 m cells: the floor spans 2 x 2
    ASSERT_EQ(c.tri_cluster.size(), s.tris.size());
    ASSERT_EQ(c.tris.size(), s.tris.size());
    std::set<int> seen;
    for (size_t k = 0; k < c.ranges.size(); ++k)
        for (int i = 0; i < c.ranges[k].y; ++i) {
            const int t = c.tris[c.ranges[k].x + i];
            EXPECT_TRUE(seen.insert(t).second) << "triangle " << t << " in two clusters";
            EXPECT_EQ(c.tri_cluster[t], int(k));
        }
    EXPECT_EQ(seen.size(), s.tris.size());
    // The floor: one cluster per 1 m cell (4 cells of 32 triangles each, by centroid).
    std::set<int> floor;
    for (int t = 0; t < 128; ++t) floor.insert(c.tri_cluster[t]);
    EXPECT_EQ(floor.size(), 4u);
    for (int id : floor) EXPECT_EQ(c.ranges[id].y, 32);
    for (int t : {128, 129, 130, 131}) EXPECT_EQ(floor.count(c.tri_cluster[t]), 0u) << t;
    EXPECT_EQ(c.ranges[c.tri_cluster[131]].y, 1);  // the emitter is alone
    // One cell over everything: the floor is one cluster.
    const rb::ClusterSet one = rb::build_clusters(s, emissive, 1);
    std::set<int> floor1;
    for (int t = 0; t < 128; ++t) floor1.insert(one.tri_cluster[t]);
    EXPECT_EQ(floor1.size(), 1u);
    EXPECT_EQ(one.tri_cluster[129] == one.tri_cluster[0] || one.tri_cluster[130] == one.tri_cluster[0], false);
}

// The near field's bins (atlas/cluster_frame.h): the frame lies in the cluster's plane and
// maps its members' extent onto [0, 1]², so each of the k_sub_bins² cells holds a part of it.
TEST(Clusters, FrameSpansTheMembersInTheirPlane) {
    const rb::ElementSet s = scene();
    std::vector<bool> emissive(s.tris.size(), false);
    const rb::ClusterSet c = rb::build_clusters(s, emissive, 2);
    const int cluster = c.tri_cluster[0];  // the floor's 1 m cell at the origin
    const rb::ClusterFrame f = rb::cluster_frame(s, c, cluster);
    ASSERT_TRUE(f.valid);
    EXPECT_NEAR(f.origin.z, 0.0f, 1e-6f);
    EXPECT_NEAR(f.u.z, 0.0f, 1e-6f);
    EXPECT_NEAR(f.v.z, 0.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(f.u, f.v), 0.0f, 1e-6f);
    glm::vec2 lo(1e9f), hi(-1e9f);
    std::set<int> cells;
    const glm::ivec4 r = c.ranges[size_t(cluster)];
    for (int k = r.x; k < r.x + r.y; ++k) {
        const rb::GpuTri& t = s.tris[size_t(c.tris[size_t(k)])];
        glm::vec3 centre(0.0f);
        for (const auto& p : t.p) {
            const glm::vec3 d = glm::vec3(p) - f.origin;
            const glm::vec2 q(glm::dot(d, f.u), glm::dot(d, f.v));
            lo = glm::min(lo, q);
            hi = glm::max(hi, q);
            centre += glm::vec3(p) / 3.0f;
        }
        const glm::vec3 d = centre - f.origin;
        const glm::ivec2 cell = glm::ivec2(glm::vec2(glm::dot(d, f.u), glm::dot(d, f.v)) * float(rb::k_sub_bins));
        cells.insert(cell.x + cell.y * rb::k_sub_bins);
    }
    EXPECT_NEAR(lo.x, 0.0f, 1e-5f);
    EXPECT_NEAR(lo.y, 0.0f, 1e-5f);
    EXPECT_NEAR(hi.x, 1.0f, 1e-5f);
    EXPECT_NEAR(hi.y, 1.0f, 1e-5f);
    EXPECT_EQ(cells.size(), size_t(rb::k_sub_bins * rb::k_sub_bins));  // 4 x 4 quads of 0.25 m: one per cell
    // No area: no frame (the shot keeps its one disc).
    rb::ElementSet flat;
    flat.tris.push_back(tri({0, 0, 0}, {1, 0, 0}, {2, 0, 0}));
    const rb::ClusterSet cf = rb::build_clusters(flat, std::vector<bool>(1, false), 1);
    EXPECT_FALSE(rb::cluster_frame(flat, cf, 0).valid);
}
