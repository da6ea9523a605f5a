// Physics of the CPU reference solver against analytic answers (issue 2's cases, issue 6's
// ground truth): point light over a plane, emissive square over a parallel receiver, the
// furnace cube, energy balance, reciprocity, and a hard shadow. Tolerances are stated per test.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/errors.h"
#include "photometry/photometry.h"
#include "reference/reference_solver.h"

using namespace rb::reference;
using glm::dvec2;
using glm::dvec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Adds a quad p0 p1 p2 p3 (counter-clockwise seen from the side it faces) as two triangles.
int add_quad(rb::Scene& scene, const glm::vec3 (&p)[4], float rho, float emission = 0.0f) {
    rb::Mesh m;
    m.positions = {p[0], p[1], p[2], p[3]};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.reflectance.assign(2, glm::vec3(rho));
    m.emission.assign(2, glm::vec3(emission));
    scene.meshes.push_back(m);
    return int(scene.meshes.size()) - 1;
}

// Axis-aligned box [lo, hi] as 6 quads facing inwards (a room) or outwards.
void add_box(rb::Scene& scene, glm::vec3 lo, glm::vec3 hi, bool inward, float rho,
             float emission = 0.0f, bool bottom = true) {
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                            {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    // Outward-facing quads (CCW seen from outside).
    const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                         {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (int i = 0; i < 6; ++i) {
        if (i == 0 && !bottom) continue;
        glm::vec3 q[4] = {c[f[i][0]], c[f[i][1]], c[f[i][2]], c[f[i][3]]};
        if (inward) std::swap(q[1], q[3]);
        add_quad(scene, q, rho, emission);
    }
}

// Barycentrics of point x (in the triangle's plane) on triangle t of a mesh.
dvec2 bary_of(const rb::Mesh& m, int t, const dvec3& x) {
    const dvec3 p0(m.positions[m.triangles[t][0]]), p1(m.positions[m.triangles[t][1]]),
        p2(m.positions[m.triangles[t][2]]);
    const dvec3 e1 = p1 - p0, e2 = p2 - p0, d = x - p0;
    const double a = glm::dot(e1, e1), b = glm::dot(e1, e2), c = glm::dot(e2, e2);
    const double r1 = glm::dot(d, e1), r2 = glm::dot(d, e2), det = a * c - b * b;
    return dvec2((c * r1 - b * r2) / det, (a * r2 - b * r1) / det);
}

// Which of the quad's two triangles holds x, with its barycentrics.
std::pair<int, dvec2> locate(const rb::Mesh& m, const dvec3& x) {
    const dvec2 b = bary_of(m, 0, x);
    if (b.x >= -1e-12 && b.y >= -1e-12 && b.x + b.y <= 1 + 1e-12) return {0, b};
    return {1, bary_of(m, 1, x)};
}

dvec3 sample(const ReferenceSolver& s, const rb::Scene& scene, int mesh, const dvec3& x,
             bool irradiance = false) {
    const auto [t, b] = locate(scene.meshes[mesh], x);
    return irradiance ? s.irradiance(mesh, {t}, {b})[0] : s.radiosity(mesh, {t}, {b})[0];
}

double corner_ff(double a, double b, double c) {  // parallel rectangle corner, Howell C-11
    const double x = a / c, y = b / c, sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
}

// F from (x, y) at distance c to the parallel rectangle [x0,x1]×[y0,y1].
double rect_ff(double x, double y, double c, double x0, double x1, double y0, double y1) {
    return corner_ff(x1 - x, y1 - y, c) - corner_ff(x0 - x, y1 - y, c) -
           corner_ff(x1 - x, y0 - y, c) + corner_ff(x0 - x, y0 - y, c);
}

double rel(double got, double want) { return std::fabs(got - want) / std::fabs(want); }

const glm::vec3 kPlane[4] = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};

}  // namespace

TEST(ReferenceSolver, PointLightOverPlane) {
    // B(x) = ρ I h / (h² + r²)^{3/2}; tolerance 0.1 % (direct only, exact up to float input).
    rb::Scene scene;
    add_quad(scene, kPlane, 0.5f);
    const double h = 1.5, intensity = 100.0;
    scene.point_lights.push_back({"p", glm::vec3(0, 0, h), glm::vec3(intensity)});
    ReferenceSolver solver(scene, ReferenceSettings{2, 4});
    solver.solve();
    double worst = 0.0;
    for (double r : {0.0, 0.3, 1.0, 2.5, 5.0})
        for (double phi : {0.0, 1.0, 2.5}) {
            const dvec3 x(r * std::cos(phi), r * std::sin(phi), 0);
            const double want = 0.5 * intensity * h / std::pow(h * h + r * r, 1.5);
            const dvec3 got = sample(solver, scene, 0, x);
            worst = std::max(worst, rel(got.y, want));
            EXPECT_NEAR(got.x, got.z, 1e-12 * want);
        }
    EXPECT_LT(worst, 1e-6);  // spec 0.1 %; measured 3e-15 (direct light only)
    RecordProperty("max_rel_error", ::testing::PrintToString(worst));
}

TEST(ReferenceSolver, EmissiveSquareOverParallelReceiver) {
    // B = ρ M F(dA → square), closed form; tolerance 0.5 %.
    rb::Scene scene;
    const float h = 1.0f, m_exitance = 10.0f, rho = 0.6f;
    add_quad(scene, kPlane, rho);
    const glm::vec3 square[4] = {{-0.5f, -0.5f, h}, {-0.5f, 0.5f, h}, {0.5f, 0.5f, h}, {0.5f, -0.5f, h}};
    add_quad(scene, square, 0.0f, m_exitance);  // faces down
    ReferenceSolver solver(scene, ReferenceSettings{4, 16});
    solver.solve();
    double worst = 0.0;
    for (dvec3 x : {dvec3(0, 0, 0), dvec3(0.3, 0.1, 0), dvec3(0.5, 0.5, 0), dvec3(1, -0.4, 0),
                    dvec3(2.5, 1, 0), dvec3(-4, 3, 0)}) {
        const double want = rho * m_exitance * rect_ff(x.x, x.y, h, -0.5, 0.5, -0.5, 0.5);
        worst = std::max(worst, rel(sample(solver, scene, 0, x).x, want));
    }
    // Spec 0.5 %; measured 4e-8 (unoccluded: the quadrature is exact).
    EXPECT_LT(worst, 1e-5);
    RecordProperty("max_rel_error", ::testing::PrintToString(worst));
}

TEST(ReferenceSolver, FurnaceCube) {
    // Closed cube, every face E and ρ: B = E/(1-ρ) everywhere; tolerance 0.5 %.
    rb::Scene scene;
    const float e = 2.0f, rho = 0.5f;
    add_box(scene, glm::vec3(0), glm::vec3(1), true, rho, e);
    ReferenceSolver solver(scene, ReferenceSettings{4, 16});
    solver.solve();
    const double want = e / (1.0 - rho);
    double worst = 0.0;
    for (const dvec3& b : solver.element_radiosity()) worst = std::max(worst, rel(b.x, want));
    for (int mesh : {0, 3, 5})
        for (dvec2 b : {dvec2(0.01, 0.01), dvec2(0.3, 0.3), dvec2(0.98, 0.01), dvec2(0.5, 0.5)})
            worst = std::max(worst, rel(solver.radiosity(mesh, {1}, {b})[0].x, want));
    EXPECT_LT(worst, 1e-6);  // spec 0.5 %; measured 1.5e-10
    EXPECT_TRUE(solver.stats().converged);
    RecordProperty("max_rel_error", ::testing::PrintToString(worst));
}

TEST(ReferenceSolver, EnergyBalanceClosedRoom) {
    // Closed room with an emitter, a point light and an occluding box: emitted = absorbed
    // (nothing escapes), within 0.5 %. Measured 0.28 % at N = 6 (0.40 % at N = 4): the point
    // collocation error at the box's footprint, shrinking as 1/N.
    rb::Scene scene;
    add_box(scene, glm::vec3(0), glm::vec3(4, 3, 2.5f), true, 0.7f);
    scene.meshes[1].emission.assign(2, glm::vec3(5.0f));  // ceiling glows
    scene.meshes[0].reflectance.assign(2, glm::vec3(0.3f, 0.4f, 0.5f));
    add_box(scene, glm::vec3(1, 1, 0), glm::vec3(2, 2, 1), false, 0.5f, 0.0f, false);
    scene.point_lights.push_back({"p", glm::vec3(3, 2, 2), glm::vec3(20.0f)});
    ReferenceSolver solver(scene, ReferenceSettings{6, 16});
    solver.solve();
    const ReferenceStats st = solver.stats();
    EXPECT_TRUE(st.converged);
    EXPECT_LT(st.residual, 1e-9);
    for (int c = 0; c < 3; ++c)
        EXPECT_LT(rel(st.absorbed_power[c], st.emitted_power[c]), 5e-3) << "channel " << c;
    RecordProperty("balance_error", ::testing::PrintToString(rel(st.absorbed_power.x, st.emitted_power.x)));
}

TEST(ReferenceSolver, Reciprocity) {
    // A_a F_ab = A_b F_ba for two non-coplanar triangles of different size; tolerance 0.5 %
    // (measured 0.2 %: centroid collocation on the receiving side, shrinking with N).
    rb::Scene scene;
    rb::Mesh m;
    m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0.2f, 0.1f, 1.5f}, {0.3f, 1.2f, 0.5f}, {1.4f, 0.2f, 0.7f}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    m.reflectance.assign(2, glm::vec3(0.0f));
    m.emission.assign(2, glm::vec3(0.0f));
    scene.meshes.push_back(m);
    ReferenceSolver solver(scene, ReferenceSettings{8, 16});
    solver.solve();
    auto area = [&](int t) {
        const glm::vec3 a = m.positions[m.triangles[t][0]], b = m.positions[m.triangles[t][1]],
                        c = m.positions[m.triangles[t][2]];
        return 0.5 * glm::length(glm::cross(dvec3(b - a), dvec3(c - a)));
    };
    const double ab = area(0) * solver.triangle_form_factor(0, 0, 0, 1);
    const double ba = area(1) * solver.triangle_form_factor(0, 1, 0, 0);
    EXPECT_GT(ab, 0.01);
    EXPECT_LT(rel(ab, ba), 5e-3);
    RecordProperty("reciprocity_error", ::testing::PrintToString(rel(ab, ba)));
}

TEST(ReferenceSolver, OccluderCastsHardShadow) {
    // Point light at 2 m, a 1 m square occluder at 1 m: shadow [-1,1]² on the plane. With a
    // black occluder the shadow is exactly 0 and the lit plane exactly direct light; with a
    // reflective underside the shadow gets only indirect light, bracketed by
    // ρ_p F(x→square) [min, max] of the underside's radiosity.
    for (float rho_under : {0.0f, 0.8f}) {
        rb::Scene scene;
        const float rho_p = 0.5f;
        add_quad(scene, kPlane, rho_p);
        const glm::vec3 top[4] = {{-0.5f, -0.5f, 1}, {0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1}};
        const glm::vec3 under[4] = {{-0.5f, -0.5f, 1}, {-0.5f, 0.5f, 1}, {0.5f, 0.5f, 1}, {0.5f, -0.5f, 1}};
        add_quad(scene, top, 0.0f);
        const int under_mesh = add_quad(scene, under, rho_under);
        const double intensity = 50.0;
        scene.point_lights.push_back({"p", glm::vec3(0, 0, 2), glm::vec3(intensity)});
        ReferenceSolver solver(scene, ReferenceSettings{4, 16});
        solver.solve();
        // Elements in mesh order, 16 per triangle: the underside's are the last 32.
        double bmin = 1e300, bmax = 0.0;
        for (int i = 2 * under_mesh * 16; i < 2 * (under_mesh + 1) * 16; ++i) {
            bmin = std::min(bmin, solver.element_radiosity()[i].x);
            bmax = std::max(bmax, solver.element_radiosity()[i].x);
        }
        for (dvec3 x : {dvec3(0, 0, 0), dvec3(0.6, -0.3, 0), dvec3(0.95, 0.95, 0)}) {
            const double b = sample(solver, scene, 0, x).x;
            EXPECT_EQ(sample(solver, scene, 0, x, true).x * rho_p, b);
            const double f = rect_ff(x.x, x.y, 1.0, -0.5, 0.5, -0.5, 0.5);
            if (rho_under == 0.0f) {
                EXPECT_EQ(b, 0.0);
            } else {
                EXPECT_GE(b, rho_p * f * bmin * 0.995);
                EXPECT_LE(b, rho_p * f * bmax * 1.005);
                EXPECT_GT(b, 0.0);
            }
        }
        if (rho_under == 0.0f)
            for (dvec3 x : {dvec3(1.05, 0, 0), dvec3(2, 2, 0), dvec3(-1.2, 0.5, 0)}) {
                const double r2 = glm::dot(x, x), want = rho_p * intensity * 2 / std::pow(4 + r2, 1.5);
                EXPECT_LT(rel(sample(solver, scene, 0, x).x, want), 1e-3);
            }
    }
}

TEST(ReferenceSolver, FurnaceCubeHighReflectanceConverges) {
    // ρ = 0.999: Gauss–Seidel needs ~10⁴ sweeps; the row sums must be 1 to ~1e-8 or B is
    // off by ρδ/(1-ρ). B = E/(1-ρ) = 1000 E within 0.01 %.
    rb::Scene scene;
    add_box(scene, glm::vec3(0), glm::vec3(1), true, 0.999f, 1.0f);
    ReferenceSettings settings{2, 4};
    settings.max_sweeps = 100000;
    ReferenceSolver solver(scene, settings);
    solver.solve();
    const double want = 1.0 / (1.0 - double(0.999f));
    for (const dvec3& b : solver.element_radiosity()) EXPECT_LT(rel(b.x, want), 1e-4);
    EXPECT_LT(rel(solver.radiosity(2, {0}, {dvec2(0.1, 0.2)})[0].x, want), 1e-4);
    EXPECT_TRUE(solver.stats().converged);
    EXPECT_GT(solver.stats().sweeps, 1000);
}
