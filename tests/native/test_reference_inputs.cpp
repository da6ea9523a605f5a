// Reference solver inputs: albedo textures, luminaires in their frame (C-γ), photometric
// units, zero-area triangles and validation errors that name the argument.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <tuple>

#include "core/errors.h"
#include "photometry/photometry.h"
#include "reference/reference_solver.h"

using namespace rb::reference;
using glm::dvec2;
using glm::dvec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// 20 m × 20 m plane at z = 0 facing up, uv = (x, y) mapped onto [0,1]².
rb::Mesh plane(float rho) {
    rb::Mesh m;
    m.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.reflectance.assign(2, glm::vec3(rho));
    m.emission.assign(2, glm::vec3(0.0f));
    m.corner_texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
    return m;
}

// Point (x, y) of the plane as (triangle, barycentrics).
std::pair<int, dvec2> on_plane(double x, double y) {
    const double s = (x + 10) / 20, t = (y + 10) / 20;
    if (t <= s) return {0, dvec2(s - t, t)};  // p = p0 + u (p1-p0) + v (p2-p0)
    return {1, dvec2(s, t - s)};
}

double query(const ReferenceSolver& s, double x, double y, bool irradiance = false) {
    const auto [t, b] = on_plane(x, y);
    return (irradiance ? s.irradiance(0, {t}, {b}) : s.radiosity(0, {t}, {b}))[0].x;
}

// I(C, γ) = 100 cd (1 - γ/180): linear in γ, so any bilinear LDT lookup reproduces it.
std::shared_ptr<rb::Photometry> linear_gamma_photometry() {
    auto p = std::make_shared<rb::Photometry>();
    p->source = "<memory>";
    p->format = "EULUMDAT";
    p->c_deg = {0, 90, 180, 270};
    p->gamma_deg = {0, 90, 180};
    for (int c = 0; c < 4; ++c) p->candela.insert(p->candela.end(), {100.0, 50.0, 0.0});
    p->max_candela = 100.0;
    p->ldt.width = 3;
    p->ldt.height = 4;
    p->ldt.gamma_max = 180.0;
    p->ldt.imax = 100.0;
    for (int c = 0; c < 4; ++c) p->ldt.values.insert(p->ldt.values.end(), {1.0f, 0.5f, 0.0f});
    return p;
}

}  // namespace

TEST(ReferenceInputs, AlbedoTextureMultipliesReflectance) {
    rb::Scene scene;
    scene.meshes.push_back(plane(0.5f));
    rb::Mesh& m = scene.meshes[0];
    m.albedo_width = m.albedo_height = 2;
    m.albedo = {{0.2f, 0.2f, 0.2f}, {0.4f, 0.4f, 0.4f}, {0.6f, 0.6f, 0.6f}, {0.8f, 0.8f, 0.8f}};
    scene.point_lights.push_back({"p", glm::vec3(0, 0, 3), glm::vec3(10.0f)});
    ReferenceSolver solver(scene, ReferenceSettings{1, 1});
    solver.solve();
    // Texel centres: (±5, ±5); row 0 is v = 0 (y = -5). Midway between two texels: the mean.
    for (auto [x, y, albedo] : {std::tuple{5.0, 5.0, 0.8}, {-5.0, -5.0, 0.2}, {-5.0, 5.0, 0.6},
                                {0.0, -5.0, 0.3}, {5.0, 0.0, 0.6}}) {
        const double h = query(solver, x, y, true);
        EXPECT_NEAR(query(solver, x, y), 0.5 * albedo * h, 1e-6 * h) << x << "," << y;  // float texels
    }
}

TEST(ReferenceInputs, LuminaireIntensityInItsFrame) {
    const double h = 2.0, rho = 0.5;
    for (bool tilted : {false, true})
        for (bool photometric : {false, true}) {
            rb::Scene scene;
            scene.meshes.push_back(plane(float(rho)));
            rb::Luminaire l;
            l.position = glm::vec3(0, 0, h);
            l.photometry = linear_gamma_photometry();
            if (tilted)  // nadir along +X: straight down is γ = 90°
                l.orientation = glm::mat3(glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0));
            scene.luminaires.push_back(l);
            ReferenceSettings settings{1, 1};
            settings.photometric = photometric;
            ReferenceSolver solver(scene, settings);
            solver.solve();
            for (double x : {-3.0, 0.0, 1.0, 4.0}) {
                const dvec3 d = glm::normalize(dvec3(x, 0, -h));
                const dvec3 n0 = tilted ? dvec3(1, 0, 0) : dvec3(0, 0, -1);
                const double gamma = std::acos(glm::dot(d, n0)) * 180 / kPi;
                const double cd = 100.0 * (1 - gamma / 180);
                const double unit = photometric ? 1.0 : 1.0 / 683.0;  // paper eq. 12
                const double want = rho * cd * unit * h / std::pow(h * h + x * x, 1.5);
                EXPECT_NEAR(query(solver, x, 0), want, 1e-9 * want) << x;
            }
        }
}

TEST(ReferenceInputs, ZeroAreaTrianglesAreSkipped) {
    rb::Scene scene;
    scene.meshes.push_back(plane(0.5f));
    rb::Mesh& m = scene.meshes[0];
    m.positions.push_back({1, 1, 0});
    m.triangles.push_back({0, 2, 4});  // collinear: (-10,-10), (10,10), (1,1)
    m.reflectance.push_back(glm::vec3(0.5f));
    m.emission.push_back(glm::vec3(1.0f));
    m.corner_texcoords.clear();
    scene.point_lights.push_back({"p", glm::vec3(0, 0, 1), glm::vec3(1.0f)});
    ReferenceSolver solver(scene, ReferenceSettings{2, 4});
    solver.solve();
    EXPECT_EQ(solver.stats().skipped_triangles, 1);
    EXPECT_EQ(solver.stats().elements, 8);
    EXPECT_EQ(solver.radiosity(0, {2}, {dvec2(0.3, 0.3)})[0], dvec3(0.0));
}

TEST(ReferenceInputs, InvalidInputNamesTheArgument) {
    auto expect_error = [](const rb::Scene& scene, const std::string& word) {
        try {
            ReferenceSolver s(scene, ReferenceSettings{1, 1});
            ADD_FAILURE() << "no error for " << word;
        } catch (const rb::InputError& e) {
            EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
        }
    };
    rb::Scene base;
    base.meshes.push_back(plane(0.5f));
    rb::Scene s = base;
    s.meshes[0].reflectance[1] = glm::vec3(1.0f);
    expect_error(s, "reflectance");
    s = base;
    s.meshes[0].positions[2].x = NAN;
    expect_error(s, "positions");
    s = base;
    s.meshes[0].triangles[0].z = 7;
    expect_error(s, "triangles");
    s = base;
    s.meshes[0].emission[0] = glm::vec3(-1.0f);
    expect_error(s, "emission");
    s = base;
    s.luminaires.push_back(rb::Luminaire{});
    expect_error(s, "photometry");
    s = base;
    s.point_lights.push_back({"p", glm::vec3(0, 0, INFINITY), glm::vec3(1.0f)});
    expect_error(s, "point_lights[0].position");
    EXPECT_THROW(ReferenceSolver(base, ReferenceSettings{0, 1}), rb::InputError);

    ReferenceSolver solver(base, ReferenceSettings{1, 1});
    EXPECT_THROW(solver.radiosity(0, {0}, {dvec2(0.2)}), std::logic_error);  // before solve()
    solver.solve();
    EXPECT_THROW(solver.radiosity(1, {0}, {dvec2(0.2)}), rb::InputError);
    EXPECT_THROW(solver.radiosity(0, {2}, {dvec2(0.2)}), rb::InputError);
    EXPECT_THROW(solver.radiosity(0, {0}, {dvec2(NAN, 0.2)}), rb::InputError);
    EXPECT_THROW(solver.irradiance(0, {0, 1}, {dvec2(0.2)}), rb::InputError);
}
