// Atlas layout and preprocess raster (paper 3, 3.1): tiles never overlap, corners sit in the
// inner region, and polygon + outline rasterisation covers every texel the triangle touches.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "atlas/atlas_layout.h"
#include "atlas/elements.h"
#include "gpu/egl_context.h"
#include "gpu/preprocess_pass.h"

namespace {

rb::Scene random_mesh(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    rb::Mesh m;
    for (int i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) m.positions.emplace_back(u(rng), u(rng), u(rng));
        m.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
    }
    m.reflectance.assign(n, glm::vec3(0.5f));
    m.emission.assign(n, glm::vec3(0.0f));
    rb::Scene s;
    s.meshes.push_back(m);
    s.meshes.push_back(m);  // a second mesh gets pages of its own
    return s;
}

TEST(AtlasLayout, TilesAreDisjointInsideTheirPageAndPerMesh) {
    rb::Scene s = random_mesh(300, 1);
    rb::Settings st;
    st.tile_size = 16;
    st.max_page_size = 128;  // forces several pages per mesh
    rb::AtlasLayout layout = rb::layout_atlas(s, st);
    std::set<std::tuple<int, int, int>> used;
    for (size_t m = 0; m < s.meshes.size(); ++m)
        for (const auto& t : layout.tiles[m]) {
            ASSERT_GE(t.page, 0);
            EXPECT_EQ(layout.pages[t.page].mesh, int(m));
            int size = layout.pages[t.page].size;
            EXPECT_LE(t.x0 + t.size, size);
            EXPECT_LE(t.y0 + t.size, size);
            EXPECT_TRUE(used.insert({t.page, t.x0, t.y0}).second) << "two tiles at one place";
            for (const auto& q : t.q) {  // corners on texel centres of the inner region
                EXPECT_GE(q.x, t.x0 + 1.5f - 1e-4f);
                EXPECT_LE(q.x, t.x0 + t.size - 1.5f + 1e-4f);
                EXPECT_GE(q.y, t.y0 + 1.5f - 1e-4f);
                EXPECT_LE(q.y, t.y0 + t.size - 1.5f + 1e-4f);
            }
        }
    EXPECT_GT(layout.pages.size(), 2u);
}

TEST(AtlasLayout, DegenerateTrianglesAreSkipped) {
    EXPECT_FALSE(rb::triangle_is_valid({0, 0, 0}, {1, 0, 0}, {2, 0, 0}));
    EXPECT_FALSE(rb::triangle_is_valid({0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}));
    EXPECT_TRUE(rb::triangle_is_valid({0, 0, 0}, {1e4f, 0, 0}, {0, 1, 0}));  // sliver 1e4:1
}

TEST(PreprocessRaster, PolygonPlusOutlineCoversEveryTouchedTexel) {
    rb::gpu::EglContext ctx;
    rb::Scene s = random_mesh(40, 2);
    s.meshes.resize(1);
    rb::Settings st;
    st.tile_size = 16;
    rb::AtlasLayout layout = rb::layout_atlas(s, st);
    rb::ElementSet set = rb::order_triangles(s, layout);
    auto occ = rb::gpu::rasterize_occupancy(layout, rb::raster_corners(set, layout));
    int missing = 0, outside = 0, total = 0;
    for (size_t g = 0; g < set.tri_refs.size(); ++g) {
        const auto& t = layout.tiles[0][set.tri_refs[g].triangle];
        const int ps = layout.pages[t.page].size;
        glm::vec2 e1 = t.q[1] - t.q[0], e2 = t.q[2] - t.q[0];
        float det = e1.x * e2.y - e1.y * e2.x;
        for (int y = t.y0; y < t.y0 + t.size; ++y)
            for (int x = t.x0; x < t.x0 + t.size; ++x) {
                glm::vec2 d = glm::vec2(x + 0.5f, y + 0.5f) - t.q[0];
                float u = (d.x * e2.y - d.y * e2.x) / det, v = (e1.x * d.y - e1.y * d.x) / det;
                float w = 1 - u - v;
                bool covered = occ[t.page][size_t(y) * ps + x] == int(g);
                bool inside = u >= 0 && v >= 0 && w >= 0;
                // distance (texels) of the centre outside each edge: barycentric x height
                float l0 = glm::length(t.q[2] - t.q[1]), l1 = glm::length(t.q[2] - t.q[0]),
                      l2 = glm::length(t.q[1] - t.q[0]);
                float a = std::abs(det);
                float dist = -std::min({w * a / l0, u * a / l1, v * a / l2});
                bool near = dist <= 1.0f;  // outline fragments lie within a texel of an edge
                total += inside;
                missing += inside && !covered;
                outside += covered && !near;
            }
        EXPECT_EQ(t.x0 % t.size, 0);
    }
    EXPECT_GT(total, 1000);
    EXPECT_EQ(missing, 0) << "texels whose centre is inside the triangle must be elements";
    EXPECT_EQ(outside, 0);
}

}  // namespace
