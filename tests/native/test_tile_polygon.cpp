// Shooter block outlines (atlas/tile_polygon.cpp), the surfaces the gather's exact polygon
// form factors integrate: over every block of a tile they must tile the triangle exactly
// (areas sum to its area, nothing outside it), at every shoot level.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "atlas/atlas_layout.h"
#include "atlas/elements.h"
#include "atlas/tile_polygon.h"

namespace {

double world_area(const std::vector<glm::dvec3>& poly) {
    glm::dvec3 sum(0.0);
    for (size_t i = 1; i + 1 < poly.size(); ++i) sum += glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]);
    return 0.5 * glm::length(sum);
}

TEST(TilePolygon, BlocksTileTheTriangleAtEveryLevel) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    rb::Mesh m;
    for (int i = 0; i < 40; ++i) {
        for (int c = 0; c < 3; ++c) m.positions.emplace_back(u(rng), u(rng), u(rng));
        m.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
    }
    m.reflectance.assign(40, glm::vec3(0.5f));
    m.emission.assign(40, glm::vec3(0.0f));
    rb::Scene s;
    s.meshes.push_back(m);
    rb::Settings st;
    st.tile_size = 16;
    rb::AtlasLayout layout = rb::layout_atlas(s, st);
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        const auto& tile = layout.tiles[0][t];
        if (tile.page < 0) continue;
        const glm::dvec3 p0(m.positions[3 * t]), p1(m.positions[3 * t + 1]), p2(m.positions[3 * t + 2]);
        const double area = 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
        rb::GpuTri gt{};
        gt.p[0] = glm::vec4(glm::vec3(p0), 1.0f);
        rb::set_tile_map(gt, tile, p0, p1, p2);
        const glm::dvec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
        for (int level = 0; level <= 4; ++level) {
            const int bs = std::min(1 << level, tile.size);
            double sum = 0.0;
            for (int by = 0; by < tile.size; by += bs)
                for (int bx = 0; bx < tile.size; bx += bs) {
                    auto poly = rb::block_polygon(tile, gt, {tile.x0 + bx, tile.y0 + by}, level);
                    ASSERT_LE(poly.size(), 8u);
                    sum += world_area(poly);
                    for (const auto& v : poly) {
                        // On the triangle's plane and inside it (barycentrics >= 0).
                        EXPECT_NEAR(glm::dot(v - p0, n), 0.0, 1e-5);
                        const double a0 = glm::dot(glm::cross(p1 - v, p2 - v), n);
                        const double a1 = glm::dot(glm::cross(p2 - v, p0 - v), n);
                        const double a2 = glm::dot(glm::cross(p0 - v, p1 - v), n);
                        EXPECT_GE(std::min({a0, a1, a2}), -1e-5 * area) << "vertex outside triangle " << t;
                    }
                }
            EXPECT_NEAR(sum, area, 1e-5 * area + 1e-9) << "triangle " << t << " level " << level;
        }
    }
}

TEST(TilePolygon, TexelCoverageOfAFullAndAnEmptySquare) {
    rb::TriangleTile tile;
    tile.size = 8;
    tile.q[0] = {1, 1};
    tile.q[1] = {7, 1};
    tile.q[2] = {1, 7};
    EXPECT_NEAR(rb::polygon_area(rb::square_in_triangle(tile, {2, 2}, 1.0)), 1.0, 1e-12);  // inside
    EXPECT_TRUE(rb::square_in_triangle(tile, {6, 6}, 1.0).empty());                          // outside
    EXPECT_NEAR(rb::polygon_area(rb::square_in_triangle(tile, {0, 0}, 8.0)), 18.0, 1e-12);  // whole
    EXPECT_NEAR(rb::polygon_area(rb::square_in_triangle(tile, {3, 4}, 1.0)), 0.5, 1e-12);   // cut by the hypotenuse
}

// The allocation-free coverage (element areas) is the clipped polygon's area, bit for bit,
// on every texel of random tiles of both windings, corners on and off texel lines.
TEST(TilePolygon, SquareCoverageIsTheClippedPolygonsAreaExactly) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 16.0f);
    int partial = 0;
    for (int t = 0; t < 200; ++t) {
        rb::TriangleTile tile;
        tile.size = 16;
        for (auto& q : tile.q) q = t % 4 == 0 ? glm::vec2(std::floor(u(rng)), std::floor(u(rng))) : glm::vec2(u(rng), u(rng));
        for (int y = -1; y <= 16; ++y)
            for (int x = -1; x <= 16; ++x) {
                const double fast = rb::square_coverage(tile, {x, y}, 1.0);
                const double slow = rb::polygon_area(rb::square_in_triangle(tile, {x, y}, 1.0));
                ASSERT_EQ(fast, slow) << "tile " << t << " texel " << x << "," << y;
                partial += fast > 0.0 && fast < 1.0;
            }
        EXPECT_EQ(rb::square_coverage(tile, {0, 0}, 16.0), rb::polygon_area(rb::square_in_triangle(tile, {0, 0}, 16.0)));
    }
    EXPECT_GT(partial, 1000);  // the clipping path was exercised, not only the whole texels
}

}  // namespace
