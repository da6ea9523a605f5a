// The receiver hierarchy's blocks (atlas/coarse_receivers.h): each fine element belongs to
// one block of its triangle's tile, and lies within the block's radius of its centroid (the
// per-texel cull drops a whole block by that sphere: an element outside it could be lost).
#include <gtest/gtest.h>

#include <cmath>

#include "atlas/coarse_receivers.h"
#include "element_scenes.h"

namespace rb {
namespace {

// One triangle with an 8x8-texel tile at page texel (16, 32): one element per texel, at
// the texel's centre on a tilted plane, except one moved well off its texel (an outline
// element, which build_coarse_receivers clamps into the nearest block).
ElementSet tilted_tile(std::vector<GpuElem>& elems) {
    ElementSet set;
    GpuTri t = test::tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    t.info = glm::ivec4(0, 64, 0, 8);
    t.tile = glm::ivec4(16, 32, 0, 0);
    set.tris.push_back(t);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            GpuElem e;
            e.pos = glm::vec3(0.1f * x + 0.05f, 0.1f * y + 0.05f, 0.03f * x - 0.02f * y + 100.0f);
            e.area = 0.01f;
            e.normal = encode_normal(glm::vec3(0, 0, 1));
            e.texel = pack_texel({16 + x, 32 + y});
            elems.push_back(e);
        }
    elems[9].pos += glm::vec3(-0.3f, 0.2f, 0.1f);
    return set;
}

TEST(CoarseReceivers, EveryElementLiesWithinItsBlocksRadius) {
    std::vector<GpuElem> elems;
    const ElementSet set = tilted_tile(elems);
    for (int level : {1, 2, 3}) {
        const CoarseReceivers cr = build_coarse_receivers(set, elems.size(), {level},
                                                          [&](size_t e) -> const GpuElem& { return elems[e]; });
        const size_t blocks = size_t(1) << (2 * (3 - level));
        ASSERT_EQ(cr.elems.size(), blocks) << level;
        ASSERT_EQ(cr.radius.size(), blocks);
        float widest = 0.0f;
        for (size_t e = 0; e < elems.size(); ++e) {
            const int c = cr.of[e];
            const float d = glm::length(elems[e].pos - cr.elems[size_t(c)].pos);
            EXPECT_LE(d, cr.radius[size_t(c)]) << "level " << level << " element " << e;
            widest = std::max(widest, cr.radius[size_t(c)]);
        }
        // Not a bound that holds whatever the input: the bounds' corner, not more. The
        // block of 2^level texels (0.1 m) with the moved element reaches ~0.4 m at most.
        const float edge = 0.1f * float(1 << level);
        EXPECT_LT(widest, 2.0f * edge + 0.5f) << level;
        EXPECT_GT(widest, 0.5f * edge) << level;
    }
}

TEST(CoarseReceivers, ABlockWithoutOneNormalHasNoFiniteRadius) {
    std::vector<GpuElem> elems;
    ElementSet set = tilted_tile(elems);
    // Level 3: one block of all 64; normals that cancel (half +z, half -z) leave it none.
    for (size_t e = 0; e < elems.size(); ++e) elems[e].normal = encode_normal(glm::vec3(0, 0, e % 2 ? 1.0f : -1.0f));
    const CoarseReceivers cr = build_coarse_receivers(set, elems.size(), {3},
                                                      [&](size_t e) -> const GpuElem& { return elems[e]; });
    ASSERT_EQ(cr.elems.size(), 1u);
    EXPECT_EQ(cr.elems[0].area, 0.0f);
    EXPECT_TRUE(std::isinf(cr.radius[0]));
}

}  // namespace
}  // namespace rb
