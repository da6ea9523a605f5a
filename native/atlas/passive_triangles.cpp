#include "atlas/passive_triangles.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <unordered_map>

namespace rb {
namespace {

// The triangle's vertices as bit patterns, rotated so the smallest comes first: the same
// key for every vertex order of one winding, another for the opposite winding.
using Key = std::array<uint32_t, 9>;

Key key_of(const glm::vec3 (&p)[3]) {
    std::array<std::array<uint32_t, 3>, 3> v;
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) {
            float x = p[i][c] == 0.0f ? 0.0f : p[i][c];  // -0 and +0 alike
            std::memcpy(&v[i][c], &x, sizeof x);
        }
    const int first = int(std::min_element(v.begin(), v.end()) - v.begin());
    Key k;
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) k[size_t(3 * i + c)] = v[size_t((first + i) % 3)][size_t(c)];
    return k;
}

struct KeyHash {
    size_t operator()(const Key& k) const {
        size_t h = 1469598103934665603ull;
        for (uint32_t x : k) h = (h ^ x) * 1099511628211ull;
        return h;
    }
};

}  // namespace

void mark_passive_triangles(const Scene& scene, ElementSet& out) {
    out.passive.assign(out.tri_refs.size(), 0);
    out.duplicates.assign(scene.meshes.size(), 0);
    out.duplicate_of_mesh.assign(scene.meshes.size(), -1);
    // Global order is by page, not by mesh: walk meshes in order so that the original is
    // the first copy in mesh order, as the warning says - emitting copies first, so that a
    // glowing face laid over a wall in place keeps its light (the wall's copy is the one
    // that only shows it).
    std::unordered_map<Key, int, KeyHash> seen;
    seen.reserve(out.tri_refs.size());
    for (int emitting = 1; emitting >= 0; --emitting)
        for (size_t m = 0; m < scene.meshes.size(); ++m) {
            const Mesh& mesh = scene.meshes[m];
            for (size_t t = 0; t < mesh.triangle_count(); ++t) {
                const int g = out.global[m][t];
                if (g < 0 || emits(mesh.emission[t]) != (emitting == 1)) continue;
                if (mesh.calculation_surface) {
                    out.passive[size_t(g)] = 1;
                    continue;
                }
                const glm::uvec3 i = mesh.triangles[t];
                const glm::vec3 p[3] = {mesh.positions[i.x], mesh.positions[i.y], mesh.positions[i.z]};
                auto [it, fresh] = seen.emplace(key_of(p), int(m));
                if (fresh) continue;
                out.passive[size_t(g)] = 1;
                ++out.duplicates[m];
                if (out.duplicate_of_mesh[m] < 0) out.duplicate_of_mesh[m] = it->second;
            }
        }
}

}  // namespace rb
