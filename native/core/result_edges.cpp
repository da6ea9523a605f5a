#include "core/result_edges.h"

#include <unordered_map>

namespace rb {
namespace {

glm::vec3 face_normal(const Mesh& m, size_t t) {
    const glm::uvec3 v = m.triangles[t];
    const glm::vec3 c = glm::cross(m.positions[v.y] - m.positions[v.x], m.positions[v.z] - m.positions[v.x]);
    const float l = glm::length(c);
    return l > 0.0f ? c / l : glm::vec3(0.0f);
}

bool same_normal(const glm::vec3& a, const glm::vec3& b) { return glm::dot(a, b) > 0.99999f; }

// Smooth across the edge from corner ka of triangle a (to ka + 1) and corner kb of b.
bool smooth(const Mesh& m, size_t a, int ka, size_t b, int kb) {
    if (same_normal(face_normal(m, a), face_normal(m, b))) return true;
    if (m.corner_normals.empty()) return false;
    // a's corners ka, ka + 1 are b's corners kb + 1, kb (the edge runs the other way in b).
    const auto& n = m.corner_normals;
    return same_normal(n[3 * a + size_t(ka)], n[3 * b + size_t((kb + 1) % 3)]) &&
           same_normal(n[3 * a + size_t((ka + 1) % 3)], n[3 * b + size_t(kb)]);
}

}  // namespace

std::vector<std::vector<glm::ivec3>> smooth_edges(const Scene& scene, const AtlasLayout& layout) {
    std::vector<std::vector<glm::ivec3>> out(scene.meshes.size());
    for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const Mesh& m = scene.meshes[mi];
        auto& nb = out[mi];
        nb.assign(m.triangles.size(), glm::ivec3(-1));
        // Directed edge (from, to) -> 3 * triangle + corner, or -2 once seen twice.
        std::unordered_map<uint64_t, int> directed;
        directed.reserve(m.triangles.size() * 3);
        auto key = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
        auto baked = [&](size_t t) { return mi < layout.tiles.size() && layout.tiles[mi][t].page >= 0; };
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            if (!baked(t)) continue;
            for (int k = 0; k < 3; ++k) {
                auto [it, fresh] = directed.emplace(key(m.triangles[t][k], m.triangles[t][(k + 1) % 3]), int(3 * t + size_t(k)));
                if (!fresh) it->second = -2;  // the same directed edge twice: not a 2-manifold edge
            }
        }
        for (size_t t = 0; t < m.triangles.size(); ++t) {
            if (!baked(t)) continue;
            for (int k = 0; k < 3; ++k) {
                const uint32_t a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
                const auto mine = directed.find(key(a, b));
                const auto other = directed.find(key(b, a));
                if (mine == directed.end() || mine->second < 0 || other == directed.end() || other->second < 0) continue;
                const int o = other->second;
                if (smooth(m, t, k, size_t(o / 3), o % 3)) nb[t][k] = o;
            }
        }
    }
    return out;
}

}  // namespace rb
