// Batched selection (gpu/selection_batch.cpp): after the best, the shooters within
// k_batch_share of its power, strongest first, at most k_batch - 1, those `accept` refuses
// and those without power left out, and none past the shot that could reach the target.
#include <gtest/gtest.h>

#include "gpu/selection_batch.h"

namespace {

using rb::gpu::batch_after;
using rb::gpu::k_batch;
using rb::gpu::k_batch_share;

constexpr double kAll = 1e30;  // no target in reach

std::vector<glm::vec4> powers(const std::vector<float>& w) {
    std::vector<glm::vec4> p;
    for (float x : w) p.emplace_back(x, x, x, x);
    return p;
}

TEST(SelectionBatch, StrongestFirstDownToTheShareOfTheBest) {
    // best = 2 (power 10); 2.5 is exactly the floor and stays, 2.4 and 0 go.
    const auto p = powers({3.0f, 2.4f, 10.0f, 9.0f, 0.0f, 2.5f, 3.0f});
    const auto got = batch_after(p, 2, 10.0f, [](int) { return true; }, kAll);
    EXPECT_EQ(got, (std::vector<int>{3, 0, 6, 5}));  // equal powers: the lower index first
    EXPECT_FLOAT_EQ(k_batch_share * 10.0f, 2.5f);
}

TEST(SelectionBatch, AtMostOneBatchAndOnlyWhatIsAccepted) {
    std::vector<float> w(100, 5.0f);
    w[0] = 6.0f;
    const auto p = powers(w);
    const auto all = batch_after(p, 0, 6.0f, [](int) { return true; }, kAll);
    ASSERT_EQ(all.size(), size_t(k_batch - 1));
    for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], int(i) + 1);
    const auto odd = batch_after(p, 0, 6.0f, [](int i) { return i % 2 == 1; }, kAll);
    ASSERT_EQ(odd.size(), size_t(k_batch - 1));
    for (int i : odd) EXPECT_EQ(i % 2, 1);
    EXPECT_TRUE(batch_after(powers({0.0f, 0.0f}), 0, 0.0f, [](int) { return true; }, kAll).empty());
}

TEST(SelectionBatch, NoShotPastTheOneThatCouldReachTheTarget) {
    // Luminance of (x, x, x) is x. The best shoots 10; 9, 8, 7, 6 follow by power.
    const auto p = powers({10.0f, 9.0f, 8.0f, 7.0f, 6.0f});
    auto all = [](int) { return true; };
    EXPECT_EQ(batch_after(p, 0, 10.0f, all, 5.0), (std::vector<int>{}));         // the best alone may reach it
    EXPECT_EQ(batch_after(p, 0, 10.0f, all, 9.99), (std::vector<int>{}));
    EXPECT_EQ(batch_after(p, 0, 10.0f, all, 10.5), (std::vector<int>{1}));       // 10 < 10.5: the next is needed
    EXPECT_EQ(batch_after(p, 0, 10.0f, all, 27.5), (std::vector<int>{1, 2, 3}));  // 10 + 9 + 8 = 27 < 27.5
    EXPECT_EQ(batch_after(p, 0, 10.0f, all, 0.0), (std::vector<int>{}));
}

}  // namespace
