#include "gpu/emitters.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/luminance.h"
#include "photometry/photometry.h"

namespace rb::gpu {

double spot_mask(const glm::vec3& shape, double t) {
    if (t <= shape.x) return 0.0;
    const double x = t - shape.x;
    double mask = 1.0;
    if (shape.y > 0.0f && x < shape.y) {
        const double s = x / shape.y;
        mask = s * s * (3.0 - 2.0 * s);
    }
    return shape.z > 0.5f ? mask * t : mask;
}

namespace {

constexpr double k_pi = 3.14159265358979323846;
constexpr double k_lm_per_w = 683.0;  // paper eq. 12: Km at 555 nm

// ∫ spot(γ) dΩ for Blender's smoothstep cone, by the midpoint rule in cos γ (exact enough:
// the integrand is smooth in cos γ except at the cone edge, where it is continuous).
double spot_solid_angle(const glm::vec3& shape) {
    const int n = 4096;
    const double cos_half = shape.x;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += spot_mask(shape, cos_half + (1.0 - cos_half) * (i + 0.5) / n);
    return 2.0 * k_pi * (1.0 - cos_half) * sum / n;
}

// n directions of equal solid angle on a Fibonacci sphere.
std::vector<glm::vec3> fibonacci_directions(int n) {
    const double golden = k_pi * (3.0 - std::sqrt(5.0));
    std::vector<glm::vec3> out(size_t(std::max(n, 0)));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
        out[size_t(i)] = glm::vec3(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
    }
    return out;
}

glm::vec3 unit(glm::vec3 v, const std::string& what) {
    float l = glm::length(v);
    if (!(l > 0.0f) || !std::isfinite(l)) throw InputError(what + " must be a non-zero finite vector");
    return v / l;
}

}  // namespace

glm::vec3 spot_shape(float spot_size, float spot_blend, bool cosine_falloff) {
    const float half = std::clamp(spot_size, 1e-4f, float(k_pi)) * 0.5f;
    const float c = std::cos(half);
    return {c, (1.0f - c) * std::clamp(spot_blend, 0.0f, 1.0f), cosine_falloff ? 1.0f : 0.0f};
}

glm::vec3 spread_shape(float spread) {
    // Below ~0.1 rad the difference tan a - a loses its digits: its Taylor term a³/3.
    const double a = std::clamp(double(spread), 1e-4, k_pi) * 0.5;
    const double t = std::tan(a);
    return {float(t), float(a > 0.05 ? 1.0 / (t - a) : 3.0 / (a * a * a)), 0.0f};
}

std::vector<double> cone_losses(const Mesh& m) {
    const SpotCone& c = m.spot_cone;
    const glm::vec3 shape = spot_shape(c.spot_size, c.spot_blend, c.cosine_falloff);
    const glm::vec3 axis = glm::normalize(c.axis);
    // The cone's edge is smooth (smoothstep) or a step whose error at 16 k directions is
    // ~1e-4 of a 30-degree cone's power.
    const int n = 16384;
    const std::vector<glm::vec3> dirs = fibonacci_directions(n);
    std::vector<double> loss(m.triangles.size(), 0.0);
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        const double power = luminance(m.emission[t]) * m.triangle_area(t);
        if (!(power > 0.0)) continue;
        const glm::uvec3 tri = m.triangles[t];
        const glm::vec3 nrm = glm::normalize(
            glm::cross(m.positions[tri.y] - m.positions[tri.x], m.positions[tri.z] - m.positions[tri.x]));
        double lobe = 0.0;  // ∫ mask cos dω over the front hemisphere, over π
        for (const auto& d : dirs) {
            const float cos_e = glm::dot(nrm, d);
            if (cos_e > 0.0f) lobe += double(cos_e) * spot_mask(shape, glm::dot(axis, d));
        }
        loss[t] = power * (1.0 - lobe * (4.0 * k_pi / n) / k_pi);
    }
    return loss;
}

double directional_power_bound(const Emitter& e, double scene_radius) {
    return 3.14159265358979 * scene_radius * scene_radius * luminance(e.sun_irradiance);
}

std::vector<Emitter> collect_emitters(const Scene& scene, const Settings& settings) {
    std::vector<Emitter> out;
    for (const auto& l : scene.point_lights) {
        Emitter e;
        e.name = l.name;
        e.position = l.position;
        e.intensity = l.intensity;
        e.power = 4.0 * k_pi * luminance(l.intensity);
        out.push_back(e);
    }
    for (const auto& l : scene.spot_lights) {
        Emitter e;
        e.name = l.name;
        e.position = l.position;
        e.intensity = l.intensity;
        e.distribution = 1;
        e.axis = unit(l.direction, "spot light direction");
        e.spot = spot_shape(l.spot_size, l.spot_blend, l.cosine_falloff);
        e.power = spot_solid_angle(e.spot) * luminance(l.intensity);
        out.push_back(e);
    }
    const double cd_to_w = settings.units == Units::Photometric ? 1.0 : 1.0 / k_lm_per_w;
    for (const auto& l : scene.luminaires) {
        Emitter e;
        e.name = l.name;
        e.position = l.position;
        e.distribution = 2;
        e.photometry = l.photometry.get();
        e.axis = glm::normalize(l.orientation[0]);
        e.r0 = glm::normalize(l.orientation[1]);
        e.u0 = glm::normalize(l.orientation[2]);
        // Texture values are I/Imax: scale back by Imax (paper 3.2) and convert units.
        e.intensity = l.color * float(l.photometry->ldt.imax * l.scale * cd_to_w);
        e.power = l.photometry->integrated_lumens() * l.scale * cd_to_w * luminance(l.color);
        out.push_back(e);
    }
    for (const auto& l : scene.directional_lights) {
        Emitter e;
        e.kind = Emitter::Kind::Directional;
        e.name = l.name;
        e.sun_dir = unit(l.direction, "directional light direction");
        e.sun_irradiance = l.irradiance;
        out.push_back(e);
    }
    if (scene.has_sky()) {
        // Equal solid angles on a Fibonacci sphere; light from d travels along -d.
        const int n = scene.sky.directions;
        const std::vector<glm::vec3> dirs = fibonacci_directions(n);
        for (int i = 0; i < n; ++i) {
            const glm::vec3 d = dirs[size_t(i)];
            Emitter e;
            e.kind = Emitter::Kind::Directional;
            e.name = "sky " + std::to_string(i);
            e.sun_dir = -d;
            e.sun_irradiance = scene.sky.radiance * float(4.0 * k_pi / n);
            e.sky = true;
            out.push_back(e);
        }
    }
    std::stable_sort(out.begin(), out.end(), [](const Emitter& a, const Emitter& b) { return a.power > b.power; });
    return out;
}

GLuint LdtTextures::texture_for(const Photometry* p) {
    auto it = m_textures.find(p);
    if (it != m_textures.end()) return it->second.id();
    const auto& ldt = p->ldt;
    if (ldt.width < 2 || ldt.height < 1 || ldt.values.size() != size_t(ldt.width) * ldt.height)
        throw InputError("photometry " + p->source + " has no light distribution texture");
    Texture t = make_texture_2d(GL_R32F, ldt.width, ldt.height);
    glTextureSubImage2D(t.id(), 0, 0, 0, ldt.width, ldt.height, GL_RED, GL_FLOAT, ldt.values.data());
    // Paper 3.2: linear filtering between measurements, repeat across C = 0/360 (rows).
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);
    check_gl("upload light distribution texture");
    GLuint id = t.id();
    m_textures.emplace(p, std::move(t));
    return id;
}

}  // namespace rb::gpu
