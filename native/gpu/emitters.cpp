#include "gpu/emitters.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/luminance.h"
#include "photometry/photometry.h"

namespace rb::gpu {
namespace {

constexpr double k_pi = 3.14159265358979323846;
constexpr double k_lm_per_w = 683.0;  // paper eq. 12: Km at 555 nm

// ∫ spot(γ) dΩ for Blender's smoothstep cone, by the midpoint rule in cos γ (exact enough:
// the integrand is smooth in cos γ except at the cone edge, where it is continuous).
double spot_solid_angle(float cos_half, float smooth, bool cosine) {
    const int n = 4096;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double t = cos_half + (1.0 - cos_half) * (i + 0.5) / n;
        double x = t - cos_half, f = 1.0;
        if (smooth > 0.0f && x < smooth) {
            double s = x / smooth;
            f = s * s * (3.0 - 2.0 * s);
        }
        sum += cosine ? f * t : f;
    }
    return 2.0 * k_pi * (1.0 - cos_half) * sum / n;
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

float spot_mask(const glm::vec3& shape, float t) {
    if (t <= shape.x) return 0.0f;
    const float x = t - shape.x;
    float mask = 1.0f;
    if (shape.y > 0.0f && x < shape.y) {
        const float s = x / shape.y;
        mask = s * s * (3.0f - 2.0f * s);
    }
    return shape.z > 0.5f ? mask * t : mask;
}

glm::vec3 spread_shape(float spread) {
    // Below ~0.1 rad the difference tan a - a loses its digits: its Taylor term a³/3.
    const double a = std::clamp(double(spread), 1e-4, k_pi) * 0.5;
    const double t = std::tan(a);
    return {float(t), float(a > 0.05 ? 1.0 / (t - a) : 3.0 / (a * a * a)), 0.0f};
}

double masked_mesh_power(const Mesh& m) {
    const SpotCone& c = m.spot_cone;
    const glm::vec3 shape = spot_shape(c.spot_size, c.spot_blend, c.cosine_falloff);
    const glm::vec3 axis = glm::normalize(c.axis);
    // Directions on a Fibonacci sphere: the cone's edge is smooth (smoothstep) or a step whose
    // error at 16 k directions is ~1e-4 of a 30-degree cone's power.
    const int n = 16384;
    std::vector<glm::vec3> dirs(n);
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = i * 2.399963229728653;  // golden angle
        dirs[size_t(i)] = glm::vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    }
    double total = 0.0;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        const double e = luminance(m.emission[t]);
        if (!(e > 0.0)) continue;
        const glm::uvec3 tri = m.triangles[t];
        const glm::vec3 cr = glm::cross(m.positions[tri.y] - m.positions[tri.x], m.positions[tri.z] - m.positions[tri.x]);
        const double area = 0.5 * glm::length(cr);
        if (!(area > 0.0)) continue;
        const glm::vec3 nrm = cr / float(2.0 * area);
        double lobe = 0.0;  // ∫ mask cos dω / π over the front hemisphere
        for (const auto& d : dirs) {
            const float cos_e = glm::dot(nrm, d);
            if (cos_e > 0.0f) lobe += double(cos_e) * spot_mask(shape, glm::dot(axis, d));
        }
        total += e * area * lobe * (4.0 * k_pi / n) / k_pi;
    }
    return total;
}

double cone_loss(const Mesh& m) {
    double lambertian = 0.0;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        const glm::uvec3 tri = m.triangles[t];
        const double area = 0.5 * glm::length(glm::cross(m.positions[tri.y] - m.positions[tri.x],
                                                          m.positions[tri.z] - m.positions[tri.x]));
        lambertian += double(luminance(m.emission[t])) * area;
    }
    return lambertian - masked_mesh_power(m);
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
        e.power = spot_solid_angle(e.spot.x, e.spot.y, l.cosine_falloff) * luminance(l.intensity);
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
        const double golden = k_pi * (3.0 - std::sqrt(5.0));
        for (int i = 0; i < n; ++i) {
            const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
            const glm::vec3 d(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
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
