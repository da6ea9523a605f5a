// GPU solver against the analytic point light over a plane (issue 2):
// B(x) = ρ I h / (h² + x²)^{3/2}. Tolerance: ≤ 1% RMS relative error away from the borders.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gpu/solver.h"
#include "gpu_scenes.h"

namespace {

TEST(GpuPointLight, MatchesInverseSquareCosineLaw) {
    rb::Scene s;
    const float rho = 0.5f, h = 1.0f, I = 10.0f;
    int mesh = rb::test::add_grid(s, 4.0f, 16, 0.0f, rho);
    s.point_lights.push_back({"lamp", {0.0f, 0.0f, h}, glm::vec3(I)});
    rb::Settings st;
    st.max_iterations = 1;  // the plane cannot light itself: the direct term is the answer
    rb::gpu::Solver solver(s, st);
    const rb::Result& r = *solver.result();
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(-2.5f, 2.5f);
    std::vector<int> tris;
    std::vector<glm::vec2> bary;
    std::vector<float> expect;
    for (int k = 0; k < 400; ++k) {
        float x = uni(rng), y = uni(rng);
        auto [t, b] = rb::test::grid_locate(s.meshes[mesh], x, y);
        ASSERT_GE(t, 0);
        tris.push_back(t);
        bary.push_back(b);
        expect.push_back(rho * I * h / std::pow(h * h + x * x + y * y, 1.5f));
    }
    auto got = r.sample(mesh, tris, bary, false);
    double se = 0.0;
    for (size_t k = 0; k < got.size(); ++k) {
        ASSERT_TRUE(std::isfinite(got[k].x));
        double rel = (got[k].x - expect[k]) / expect[k];
        se += rel * rel;
    }
    double rms = std::sqrt(se / got.size());
    RecordProperty("rms_relative_error", std::to_string(rms));
    std::printf("point light over plane: RMS relative error %.4f%%\n", 100.0 * rms);
    EXPECT_LT(rms, 0.01);
    EXPECT_EQ(r.stats.stop_reason, "max_iterations");
}

}  // namespace
