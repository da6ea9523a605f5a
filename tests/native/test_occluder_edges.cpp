// occluder_edges: the triangle across each edge, found by world position (the lamp and sun
// ray test walks over it, gather.comp walk_crosses).
#include <gtest/gtest.h>

#include "atlas/occluder_edges.h"

namespace {

rb::GpuTri tri(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    rb::GpuTri t{};
    t.p[0] = glm::vec4(a, 1.0f);
    t.p[1] = glm::vec4(b, 1.0f);
    t.p[2] = glm::vec4(c, 1.0f);
    return t;
}

}  // namespace

TEST(OccluderEdges, QuadDiagonalAndAWallOfAnotherMeshMeetAcrossTheirEdges) {
    // A floor quad split along (0,0,0)-(1,1,0), and a wall on its edge y = 1 whose corners,
    // written by another object's matrix, are off by float rounding.
    const float e = 1e-7f;
    std::vector<rb::GpuTri> t = {
        tri({0, 0, 0}, {1, 0, 0}, {1, 1, 0}),          // edges: 0-1 (y=0), 1-2 (x=1), 2-0 diagonal
        tri({0, 0, 0}, {1, 1, 0}, {0, 1, 0}),          // 0-1 diagonal, 1-2 (y=1), 2-0 (x=0)
        tri({1 + e, 1, 0}, {0, 1 - e, 0}, {0, 1, 1}),  // wall: edge 0-1 on the floor's y = 1
    };
    auto n = rb::occluder_edges(t);
    EXPECT_EQ(n[0], glm::ivec4(-1, -1, 1, -1));
    EXPECT_EQ(n[1], glm::ivec4(0, 2, -1, -1));
    EXPECT_EQ(n[2], glm::ivec4(1, -1, -1, -1));
}

TEST(OccluderEdges, AFinOnAnEdgeKeepsTheFirstNeighbourAndDegenerateEdgesNone) {
    std::vector<rb::GpuTri> t = {
        tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}),
        tri({1, 0, 0}, {0, 0, 0}, {0, -1, 0}),
        tri({0, 0, 0}, {1, 0, 0}, {0, 0, 1}),   // a third on edge (0,0,0)-(1,0,0)
        tri({2, 0, 0}, {2, 0, 0}, {3, 0, 0}),   // zero-length edge 0-1
    };
    auto n = rb::occluder_edges(t);
    EXPECT_EQ(n[0].x, 1);
    EXPECT_EQ(n[1].x, 0);
    EXPECT_EQ(n[2].x, 0);
    EXPECT_EQ(n[3].x, -1);
    EXPECT_TRUE(rb::occluder_edges({}).empty());
}
