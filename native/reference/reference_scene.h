// The reference solver's validated, double-precision copy of an rb::Scene: triangles with
// their attributes, albedo textures, and the lights with their direct irradiance.
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "reference/bvh.h"

namespace rb::reference {

struct RefTriangle {
    glm::dvec3 p[3];
    glm::dvec3 normal{0.0};        // unit geometric normal (zero when degenerate)
    double area = 0.0;             // m²; 0 = skipped (no elements, radiosity 0)
    glm::dvec3 corner_normal[3];   // shading normals, = normal when the mesh has none
    glm::dvec2 uv[3];              // albedo texture coordinates (when the mesh has a texture)
    glm::dvec3 reflectance{0.0}, emission{0.0};
    int mesh = 0;
};

struct RefLight {
    glm::dvec3 position{0.0};
    glm::dvec3 intensity{0.0};           // W/sr (or cd) per channel; isotropic part
    const Photometry* photometry = nullptr;  // luminaire distribution, null for point lights
    glm::dmat3 frame{1.0};               // columns n0 (γ=0), r0 (C0), u0 (C90)
    double cd_to_output = 1.0;           // 1/683 W/lm (paper eq. 12), or 1 photometric
};

class ReferenceScene {
public:
    // Validates everything (throws rb::InputError naming the offending field).
    ReferenceScene(const Scene& scene, bool photometric);

    const std::vector<RefTriangle>& triangles() const { return m_triangles; }
    const Bvh& bvh() const { return m_bvh; }
    int mesh_count() const { return static_cast<int>(m_first.size()) - 1; }
    // Global triangle index of (mesh, local triangle); throws InputError when out of range.
    int global_index(int mesh, int triangle) const;
    int mesh_triangle_count(int mesh) const { return m_first[mesh + 1] - m_first[mesh]; }

    glm::dvec3 position(int tri, const glm::dvec2& bary) const;
    glm::dvec3 shading_normal(int tri, const glm::dvec2& bary) const;
    // ρ(x) = triangle reflectance × bilinear albedo sample (repeat wrap, row 0 = v 0).
    glm::dvec3 reflectance(int tri, const glm::dvec2& bary) const;

    // Irradiance at x (normal n, on triangle `tri`) from all point lights and luminaires:
    // Σ I(ω)·cosθ / r² with a shadow ray, W/m² (lux when photometric).
    glm::dvec3 direct_irradiance(const glm::dvec3& x, const glm::dvec3& n, int tri) const;
    // Total flux the lights emit (W or lm), for the energy balance.
    glm::dvec3 light_power() const;

private:
    void add_mesh(const Mesh& mesh, int index);
    glm::dvec3 light_intensity(const RefLight& light, const glm::dvec3& dir) const;

    std::shared_ptr<const Scene> m_scene;  // keeps albedo images and photometry alive
    std::vector<RefTriangle> m_triangles;
    std::vector<int> m_first;  // first global triangle of each mesh, plus the total
    std::vector<RefLight> m_lights;
    Bvh m_bvh;
};

}  // namespace rb::reference
