// Element normals in 32 bits (atlas/elements.h encode_normal, octahedral snorm16 x 2; decoded
// by shaders/common.glsl elem_normal with the same arithmetic as decode_normal): how far a
// normal moves, over the whole sphere and at the exact directions flat scenes use.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "atlas/elements.h"

namespace {

double angle(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 x = glm::normalize(glm::dvec3(a)), y = glm::normalize(glm::dvec3(b));
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

TEST(NormalEncoding, WithinTwoTenThousandthsOfARadianOverTheSphere) {
    std::mt19937 rng(11);
    std::normal_distribution<float> g(0.0f, 1.0f);
    double worst = 0.0, sum = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        glm::vec3 v(g(rng), g(rng), g(rng));
        if (glm::length(v) < 1e-3f) continue;
        v = glm::normalize(v);
        const glm::vec3 d = rb::decode_normal(rb::encode_normal(v));
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
        const double a = angle(v, d);
        worst = std::max(worst, a);
        sum += a;
    }
    // A code step is 1/32767 of the octahedron's unit square, stretched up to ~4x where the
    // octahedron's faces meet: measured 1.27e-4 rad at worst, 4.5e-5 mean (a cosine moves by
    // at most that, against the solver's 0.2% analytic bounds).
    EXPECT_LT(worst, 2e-4);
    EXPECT_LT(sum / n, 6e-5);
}

TEST(NormalEncoding, AxesAndDiagonalsAreExact) {
    for (const glm::vec3 v : {glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0),
                              glm::vec3(0, 0, 1), glm::vec3(0, 0, -1)}) {
        const glm::vec3 d = rb::decode_normal(rb::encode_normal(v));
        EXPECT_EQ(d, v);
    }
    const glm::vec3 diag = glm::normalize(glm::vec3(1, 1, 0));  // a 45-degree wall: between two codes
    EXPECT_LT(angle(rb::decode_normal(rb::encode_normal(diag)), diag), 1e-4);
}

TEST(NormalEncoding, ZeroAndUnnormalisedInputs) {
    // A zero vector (a coarse receiver whose normals cancel: its area 0 marks it) packs as +z.
    EXPECT_EQ(rb::decode_normal(rb::encode_normal(glm::vec3(0.0f))), glm::vec3(0, 0, 1));
    // Length does not matter, only direction.
    const glm::vec3 v(0.3f, -2.0f, 0.7f);
    EXPECT_LT(angle(rb::decode_normal(rb::encode_normal(v * 40.0f)), v), 2e-4);
}

}  // namespace
