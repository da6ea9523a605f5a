#include "reference/reference_scene.h"

#include <cmath>
#include <string>

#include "core/errors.h"
#include "photometry/photometry.h"

namespace rb::reference {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLumensPerWatt = 683.0;  // paper eq. 12

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string mesh_field(int mesh, const char* field) {
    return "scene.meshes[" + std::to_string(mesh) + "]." + field;
}

void require(bool ok, const std::string& what) {
    if (!ok) throw InputError(what);
}

// Per-element sizes and value ranges of one mesh (DESIGN.md habit 4 on the C++ side).
void validate_mesh(const Mesh& m, int i) {
    const size_t t = m.triangles.size();
    for (const glm::vec3& p : m.positions)
        require(finite(p), mesh_field(i, "positions") + " must be finite");
    for (const glm::uvec3& tri : m.triangles)
        for (int k = 0; k < 3; ++k)
            require(tri[k] < m.positions.size(),
                    mesh_field(i, "triangles") + " index out of range");
    require(m.reflectance.size() == t,
            mesh_field(i, "reflectance") + " must have one entry per triangle");
    for (const glm::vec3& r : m.reflectance)
        for (int k = 0; k < 3; ++k)
            require(std::isfinite(r[k]) && r[k] >= 0.0f && r[k] < 1.0f,
                    mesh_field(i, "reflectance") + " must be in [0,1)");
    require(m.emission.empty() || m.emission.size() == t,
            mesh_field(i, "emission") + " must be empty or have one entry per triangle");
    for (const glm::vec3& e : m.emission)
        require(finite(e) && e.x >= 0.0f && e.y >= 0.0f && e.z >= 0.0f,
                mesh_field(i, "emission") + " must be finite and >= 0");
    require(m.corner_normals.empty() || m.corner_normals.size() == 3 * t,
            mesh_field(i, "corner_normals") + " must be empty or 3 per triangle");
    for (const glm::vec3& n : m.corner_normals)
        require(finite(n), mesh_field(i, "corner_normals") + " must be finite");
    if (!m.has_albedo_texture()) return;
    require(m.albedo_width > 0 && m.albedo_height > 0 &&
                m.albedo.size() == size_t(m.albedo_width) * size_t(m.albedo_height),
            mesh_field(i, "albedo") + " must hold albedo_width*albedo_height texels");
    require(m.corner_texcoords.size() == 3 * t,
            mesh_field(i, "corner_texcoords") + " must be 3 per triangle with a texture");
    for (const glm::vec2& uv : m.corner_texcoords)
        require(std::isfinite(uv.x) && std::isfinite(uv.y),
                mesh_field(i, "corner_texcoords") + " must be finite");
    for (const glm::vec3& a : m.albedo)
        require(finite(a) && a.x >= 0.0f && a.y >= 0.0f && a.z >= 0.0f && a.x <= 1.0f &&
                    a.y <= 1.0f && a.z <= 1.0f,
                mesh_field(i, "albedo") + " texels must be in [0,1]");
}

glm::dvec3 lerp3(const glm::dvec3 c[3], const glm::dvec2& b) {
    return (1.0 - b.x - b.y) * c[0] + b.x * c[1] + b.y * c[2];
}

}  // namespace

ReferenceScene::ReferenceScene(const Scene& scene, bool photometric)
    : m_scene(std::make_shared<const Scene>(scene)) {
    m_first.push_back(0);
    for (size_t i = 0; i < m_scene->meshes.size(); ++i) {
        validate_mesh(m_scene->meshes[i], static_cast<int>(i));
        add_mesh(m_scene->meshes[i], static_cast<int>(i));
        m_first.push_back(static_cast<int>(m_triangles.size()));
    }
    for (size_t i = 0; i < m_scene->point_lights.size(); ++i) {
        const PointLight& l = m_scene->point_lights[i];
        const std::string name = "scene.point_lights[" + std::to_string(i) + "]";
        require(finite(l.position), name + ".position must be finite");
        require(finite(l.intensity) && l.intensity.x >= 0.0f && l.intensity.y >= 0.0f &&
                    l.intensity.z >= 0.0f,
                name + ".intensity must be finite and >= 0");
        m_lights.push_back(RefLight{glm::dvec3(l.position), glm::dvec3(l.intensity)});
    }
    for (size_t i = 0; i < m_scene->luminaires.size(); ++i) {
        const Luminaire& l = m_scene->luminaires[i];
        const std::string name = "scene.luminaires[" + std::to_string(i) + "]";
        require(l.photometry != nullptr, name + ".photometry must be set");
        require(finite(l.position), name + ".position must be finite");
        require(std::isfinite(l.scale) && l.scale >= 0.0f && finite(l.color) &&
                    l.color.x >= 0.0f && l.color.y >= 0.0f && l.color.z >= 0.0f,
                name + ".scale and .color must be finite and >= 0");
        RefLight r;
        r.position = glm::dvec3(l.position);
        r.intensity = glm::dvec3(l.color) * double(l.scale);
        r.photometry = l.photometry.get();
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 axis(l.orientation[c]);
            const double len = glm::length(axis);
            require(std::isfinite(len) && len > 0.0, name + ".orientation columns must be non-zero");
            r.frame[c] = axis / len;
        }
        r.cd_to_output = photometric ? 1.0 : 1.0 / kLumensPerWatt;
        m_lights.push_back(r);
    }
    std::vector<BvhTriangle> occluders;
    for (size_t t = 0; t < m_triangles.size(); ++t) {
        const RefTriangle& tri = m_triangles[t];
        // A calculation surface (core/scene.h) receives light and casts no shadow.
        if (tri.area > 0.0 && !m_scene->meshes[size_t(tri.mesh)].calculation_surface)
            occluders.push_back({tri.p[0], tri.p[1], tri.p[2], int(t)});
    }
    m_bvh = Bvh(std::move(occluders));
}

void ReferenceScene::add_mesh(const Mesh& m, int index) {
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        RefTriangle r;
        r.mesh = index;
        for (int k = 0; k < 3; ++k) r.p[k] = glm::dvec3(m.positions[m.triangles[t][k]]);
        const glm::dvec3 c = glm::cross(r.p[1] - r.p[0], r.p[2] - r.p[0]);
        const double len = glm::length(c);
        if (len > 0.0 && std::isfinite(len)) {
            r.normal = c / len;
            r.area = 0.5 * len;
        }
        for (int k = 0; k < 3; ++k) {
            r.corner_normal[k] = r.normal;
            if (!m.corner_normals.empty()) r.corner_normal[k] = glm::dvec3(m.corner_normals[3 * t + k]);
            if (m.has_albedo_texture()) r.uv[k] = glm::dvec2(m.corner_texcoords[3 * t + k]);
        }
        r.reflectance = glm::dvec3(m.reflectance[t]);
        if (!m.emission.empty()) r.emission = glm::dvec3(m.emission[t]);
        m_triangles.push_back(r);
    }
}

int ReferenceScene::global_index(int mesh, int triangle) const {
    require(mesh >= 0 && mesh < mesh_count(),
            "mesh_id " + std::to_string(mesh) + " out of range [0, " +
                std::to_string(mesh_count()) + ")");
    require(triangle >= 0 && triangle < mesh_triangle_count(mesh),
            "triangle_ids: " + std::to_string(triangle) + " out of range [0, " +
                std::to_string(mesh_triangle_count(mesh)) + ")");
    return m_first[mesh] + triangle;
}

glm::dvec3 ReferenceScene::position(int tri, const glm::dvec2& bary) const {
    return lerp3(m_triangles[tri].p, bary);
}

glm::dvec3 ReferenceScene::shading_normal(int tri, const glm::dvec2& bary) const {
    const RefTriangle& t = m_triangles[tri];
    const glm::dvec3 n = lerp3(t.corner_normal, bary);
    const double len = glm::length(n);
    // Opposing corner normals can cancel: fall back to the geometric normal.
    return (len > 1e-12 && std::isfinite(len)) ? n / len : t.normal;
}

glm::dvec3 ReferenceScene::reflectance(int tri, const glm::dvec2& bary) const {
    const RefTriangle& t = m_triangles[tri];
    const Mesh& m = m_scene->meshes[t.mesh];
    if (!m.has_albedo_texture()) return t.reflectance;
    const glm::dvec2 uv = (1.0 - bary.x - bary.y) * t.uv[0] + bary.x * t.uv[1] + bary.y * t.uv[2];
    // Texel centres at (i + 0.5)/w, as GL_LINEAR with GL_REPEAT samples.
    const double s = uv.x * m.albedo_width - 0.5, r = uv.y * m.albedo_height - 0.5;
    const double fs = std::floor(s), fr = std::floor(r);
    const double ws = s - fs, wr = r - fr;
    auto wrap = [](double i, int n) { return int(((long long)i % n + n) % n); };
    const int s0 = wrap(fs, m.albedo_width), s1 = wrap(fs + 1, m.albedo_width);
    const int r0 = wrap(fr, m.albedo_height), r1 = wrap(fr + 1, m.albedo_height);
    auto texel = [&](int i, int j) { return glm::dvec3(m.albedo[size_t(j) * m.albedo_width + i]); };
    const glm::dvec3 a = glm::mix(texel(s0, r0), texel(s1, r0), ws);
    const glm::dvec3 b = glm::mix(texel(s0, r1), texel(s1, r1), ws);
    return t.reflectance * glm::mix(a, b, wr);
}

glm::dvec3 ReferenceScene::light_intensity(const RefLight& light, const glm::dvec3& dir) const {
    if (light.photometry == nullptr) return light.intensity;
    // C-γ of the emitted direction in the luminaire frame (DESIGN.md units and conventions).
    const double cg = glm::clamp(glm::dot(dir, light.frame[0]), -1.0, 1.0);
    const double gamma = std::acos(cg) * 180.0 / kPi;
    double c = std::atan2(glm::dot(dir, light.frame[2]), glm::dot(dir, light.frame[1])) * 180.0 / kPi;
    if (c < 0.0) c += 360.0;
    if (c >= 360.0) c -= 360.0;
    return light.intensity * light.photometry->intensity(c, gamma) * light.cd_to_output;
}

glm::dvec3 ReferenceScene::direct_irradiance(const glm::dvec3& x, const glm::dvec3& n,
                                             int tri) const {
    glm::dvec3 sum(0.0);
    for (const RefLight& light : m_lights) {
        const glm::dvec3 d = light.position - x;
        const double r2 = glm::dot(d, d);
        if (!(r2 > 0.0) || !std::isfinite(r2)) continue;  // light on the point: no cosθ
        const double r = std::sqrt(r2);
        const double cos_theta = glm::dot(n, d) / r;
        if (cos_theta <= 0.0) continue;
        if (m_bvh.occluded(x, light.position, tri, -1)) continue;
        sum += light_intensity(light, -d / r) * (cos_theta / r2);  // inverse-square law
    }
    return sum;
}

glm::dvec3 ReferenceScene::light_power() const {
    glm::dvec3 sum(0.0);
    for (const RefLight& light : m_lights) {
        if (light.photometry == nullptr)
            sum += 4.0 * kPi * light.intensity;  // isotropic: Φ = 4π I
        else
            sum += light.intensity * light.photometry->integrated_lumens() * light.cd_to_output;
    }
    return sum;
}

}  // namespace rb::reference
