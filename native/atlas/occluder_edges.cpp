#include "atlas/occluder_edges.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace rb {

namespace {

using Key = std::array<int64_t, 3>;

struct EdgeKey {
    Key a, b;  // ordered: a < b
    bool operator==(const EdgeKey& o) const { return a == o.a && b == o.b; }
};

struct EdgeHash {
    size_t operator()(const EdgeKey& e) const {
        uint64_t h = 1469598103934665603ull;
        for (int64_t v : e.a) h = (h ^ uint64_t(v)) * 1099511628211ull;
        for (int64_t v : e.b) h = (h ^ uint64_t(v)) * 1099511628211ull;
        return size_t(h);
    }
};

}  // namespace

std::vector<glm::ivec4> occluder_edges(const std::vector<GpuTri>& tris) {
    std::vector<glm::ivec4> out(tris.size(), glm::ivec4(-1));
    if (tris.empty()) return out;
    glm::vec3 lo(tris[0].p[0]), hi = lo;
    for (const GpuTri& t : tris)
        for (const glm::vec4& p : t.p) {
            lo = glm::min(lo, glm::vec3(p));
            hi = glm::max(hi, glm::vec3(p));
        }
    // One grid step of ~1e-6 of the extent: vertices written by one mesh are bit-equal,
    // those of two objects placed by their own matrices agree to float rounding.
    const double step = std::max(double(glm::length(hi - lo)) * 1e-6, 1e-12);
    auto key = [&](const glm::vec4& p) {
        return Key{int64_t(std::llround(p.x / step)), int64_t(std::llround(p.y / step)),
                   int64_t(std::llround(p.z / step))};
    };
    std::unordered_map<EdgeKey, int, EdgeHash> first;  // edge -> 3 * triangle + edge
    first.reserve(tris.size() * 3);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            Key a = key(tris[t].p[k]), b = key(tris[t].p[(k + 1) % 3]);
            if (a == b) continue;
            if (b < a) std::swap(a, b);
            auto [it, fresh] = first.emplace(EdgeKey{a, b}, int(3 * t + k));
            if (fresh) continue;
            const int other = it->second / 3, other_edge = it->second % 3;
            if (other == int(t)) continue;
            out[t][k] = other;
            if (out[other][other_edge] < 0) out[other][other_edge] = int(t);
        }
    return out;
}

}  // namespace rb
