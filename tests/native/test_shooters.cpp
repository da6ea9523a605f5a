// Adaptive substructuring (gpu/shooters.cpp): 2x2 sibling blocks of nearly uniform
// radiosity merge into exactly the parent block shooter_build.comp would make; a sibling
// without power (a shadow edge) or outside the tolerance keeps the group apart.
#include <gtest/gtest.h>

#include <algorithm>

#include "gpu/shooters.h"

namespace {

using rb::gpu::LevelledShooter;
using rb::gpu::merge_uniform_blocks;
using rb::gpu::ShooterElement;

// A block at local block (bx, by) of level `level` in a tile at `origin`; its area-weighted
// normal sum has length `area` (a flat block), its power is radiosity * area.
ShooterElement block(glm::ivec2 origin, int level, int bx, int by, glm::vec3 centre, float area, float radiosity,
                     glm::vec3 normal = {0, 0, 1}) {
    ShooterElement s{};
    s.pos_area = glm::vec4(centre, area);
    s.normal = glm::vec4(glm::normalize(normal), area);
    s.power = glm::vec4(glm::vec3(radiosity * area), radiosity * area);
    const glm::ivec2 corner = origin + (glm::ivec2(bx, by) << level);
    s.block = glm::vec4(float(corner.x), float(corner.y), 0.0f, 0.0f);
    return s;
}

TEST(Shooters, UniformSiblingsBecomeTheirParentExactly) {
    const glm::ivec2 origin(32, 48);
    std::vector<ShooterElement> b = {
        block(origin, 2, 0, 0, {0.0f, 0.0f, 0.0f}, 1.0f, 10.0f), block(origin, 2, 1, 0, {1.0f, 0.0f, 0.0f}, 1.0f, 10.5f),
        block(origin, 2, 0, 1, {0.0f, 1.0f, 0.0f}, 0.5f, 9.6f),  block(origin, 2, 1, 1, {1.0f, 1.0f, 0.0f}, 0.25f, 10.2f)};
    const auto out = merge_uniform_blocks(b, 2, origin, 16, 0.1f);  // 4 x 4 blocks of 4 texels
    ASSERT_EQ(out.size(), 1u);
    const LevelledShooter& p = out[0];
    EXPECT_EQ(p.level, 3);
    EXPECT_FLOAT_EQ(p.s.pos_area.w, 2.75f);
    EXPECT_NEAR(p.s.pos_area.x, (1.0f * 0 + 1.0f * 1 + 0.5f * 0 + 0.25f * 1) / 2.75f, 1e-6);
    EXPECT_NEAR(p.s.pos_area.y, (0.5f + 0.25f) / 2.75f, 1e-6);
    EXPECT_NEAR(p.s.power.w, 10.0f + 10.5f + 4.8f + 2.55f, 1e-4);  // power is conserved
    EXPECT_NEAR(p.s.normal.z, 1.0f, 1e-6);
    EXPECT_NEAR(p.s.normal.w, 2.75f, 1e-6);
    EXPECT_EQ(int(p.s.block.x), origin.x);  // the parent's corner
    EXPECT_EQ(int(p.s.block.y), origin.y);
}

TEST(Shooters, TiltedNormalsMergeByTheirAreaWeightedSum) {
    const glm::ivec2 origin(0, 0);
    std::vector<ShooterElement> b = {block(origin, 1, 0, 0, {0, 0, 0}, 3.0f, 1.0f, {1, 0, 1}),
                                     block(origin, 1, 1, 0, {1, 0, 0}, 1.0f, 1.0f, {-1, 0, 1})};
    const auto out = merge_uniform_blocks(b, 1, origin, 8, 0.1f);
    ASSERT_EQ(out.size(), 1u);
    const glm::vec3 expect = glm::normalize(3.0f * glm::normalize(glm::vec3(1, 0, 1)) + glm::normalize(glm::vec3(-1, 0, 1)));
    EXPECT_NEAR(glm::length(glm::vec3(out[0].s.normal) - expect), 0.0f, 1e-6);
}

TEST(Shooters, ShadowEdgesAndGradientsKeepTheirBlocks) {
    const glm::ivec2 origin(16, 0);
    // Group (0, 0): one sibling in shadow (no power). Group (1, 0): a 30% step. Group (0, 1):
    // uniform, so it merges. Group (1, 1): a single block (the others lie outside the
    // triangle): nothing to compare, kept.
    std::vector<ShooterElement> b = {
        block(origin, 1, 0, 0, {0, 0, 0}, 1, 5.0f), block(origin, 1, 1, 0, {1, 0, 0}, 1, 0.0f),
        block(origin, 1, 2, 0, {2, 0, 0}, 1, 5.0f), block(origin, 1, 3, 0, {3, 0, 0}, 1, 6.5f),
        block(origin, 1, 0, 2, {0, 2, 0}, 1, 2.0f), block(origin, 1, 1, 3, {1, 3, 0}, 1, 2.1f),
        block(origin, 1, 2, 2, {2, 2, 0}, 1, 7.0f)};
    const auto out = merge_uniform_blocks(b, 1, origin, 8, 0.1f);
    ASSERT_EQ(out.size(), 6u);
    int merged = 0;
    float power = 0.0f;
    for (const auto& l : out) {
        merged += l.level == 2;
        power += l.s.power.w;
        if (l.level == 2) {
            EXPECT_EQ(int(l.s.block.x), origin.x);
            EXPECT_EQ(int(l.s.block.y), origin.y + 4);
        }
    }
    EXPECT_EQ(merged, 1);
    EXPECT_NEAR(power, 5 + 0 + 5 + 6.5f + 2 + 2.1f + 7, 1e-4);
}

TEST(Shooters, OffOrOneBlockPerTileChangesNothing) {
    const glm::ivec2 origin(0, 0);
    std::vector<ShooterElement> b = {block(origin, 3, 0, 0, {0, 0, 0}, 1, 1), block(origin, 3, 1, 0, {1, 0, 0}, 1, 1)};
    EXPECT_EQ(merge_uniform_blocks(b, 3, origin, 16, 0.0f).size(), 2u);  // tolerance 0: off
    std::vector<ShooterElement> one = {block(origin, 4, 0, 0, {0, 0, 0}, 1, 1)};
    const auto out = merge_uniform_blocks(one, 4, origin, 16, 0.5f);  // the block is the tile
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].level, 4);
}

}  // namespace
