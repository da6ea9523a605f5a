// Small scenes for the GPU solver tests, built straight into rb::Scene.
#pragma once

#include <utility>

#include <glm/glm.hpp>

#include "core/scene.h"

namespace rb::test {

// n x n grid of quads (2 triangles each) in the plane z = z0 over [-half, half]², facing +Z
// (or -Z when down). Returns the mesh index.
inline int add_grid(Scene& s, float half, int n, float z0, float rho, float emission = 0.0f, bool down = false) {
    Mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            m.positions.emplace_back(-half + 2 * half * i / n, -half + 2 * half * j / n, z0);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            unsigned a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            if (!down) {
                m.triangles.push_back({a, b, c});
                m.triangles.push_back({a, c, d});
            } else {
                m.triangles.push_back({a, c, b});
                m.triangles.push_back({a, d, c});
            }
        }
    m.reflectance.assign(m.triangles.size(), glm::vec3(rho));
    m.emission.assign(m.triangles.size(), glm::vec3(emission));
    s.meshes.push_back(m);
    return int(s.meshes.size()) - 1;
}

// Axis-aligned box [lo, hi], faces subdivided n x n, normals facing inwards (a closed room).
inline void add_room(Scene& s, glm::vec3 lo, glm::vec3 hi, int n, float rho, float emission = 0.0f) {
    Mesh m;
    auto face = [&](glm::vec3 o, glm::vec3 u, glm::vec3 v) {  // normal = cross(u, v)
        unsigned base = unsigned(m.positions.size());
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.positions.push_back(o + u * (float(i) / n) + v * (float(j) / n));
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                unsigned a = base + j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
                m.triangles.push_back({a, b, c});
                m.triangles.push_back({a, c, d});
            }
    };
    glm::vec3 d = hi - lo;
    glm::vec3 X(d.x, 0, 0), Y(0, d.y, 0), Z(0, 0, d.z);
    face(lo, X, Y);                 // floor, normal +Z
    face(lo + Z, Y, X);             // ceiling, normal -Z
    face(lo, Z, X);                 // y = lo, normal +Y... cross(Z, X) = +Y
    face(lo + Y, X, Z);             // y = hi, normal -Y
    face(lo, Y, Z);                 // x = lo, normal +X
    face(lo + X, Z, Y);             // x = hi, normal -X
    m.reflectance.assign(m.triangles.size(), glm::vec3(rho));
    m.emission.assign(m.triangles.size(), glm::vec3(emission));
    s.meshes.push_back(m);
}

// Barycentrics (u, v) of the point (x, y) in the grid made by add_grid, and its triangle.
inline std::pair<int, glm::vec2> grid_locate(const Mesh& m, float x, float y) {
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        glm::vec2 p0(m.positions[m.triangles[t].x]), p1(m.positions[m.triangles[t].y]), p2(m.positions[m.triangles[t].z]);
        glm::vec2 e1 = p1 - p0, e2 = p2 - p0, d = glm::vec2(x, y) - p0;
        float det = e1.x * e2.y - e1.y * e2.x;
        float u = (d.x * e2.y - d.y * e2.x) / det, v = (e1.x * d.y - e1.y * d.x) / det;
        if (u >= -1e-6f && v >= -1e-6f && u + v <= 1.0f + 1e-6f) return {int(t), {u, v}};
    }
    return {-1, {0, 0}};
}

}  // namespace rb::test
