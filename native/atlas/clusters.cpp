#include "atlas/clusters.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace rb {
namespace {

// 24 bins: the dominant axis with its sign (6 cube faces), then the signs of the other two
// components (4 quadrants of that face). Components within 1e-3 of zero count as positive:
// the cross product of an axis-aligned floor's float corners gives ±1e-9 there, which must
// not split coplanar triangles.
int normal_bin(const glm::dvec3& n) {
    const glm::dvec3 a = glm::abs(n);
    const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    const int face = 2 * axis + (n[axis] < 0.0 ? 1 : 0);
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    return face * 4 + (n[u] < -1e-3 ? 1 : 0) + (n[v] < -1e-3 ? 2 : 0);
}

glm::dvec3 bin_axis(int bin) {
    glm::dvec3 d(0.0);
    d[(bin / 4) / 2] = (bin / 4) % 2 ? -1.0 : 1.0;
    return d;
}

uint64_t key_of(const glm::ivec3& c, int bin, int64_t plane) {
    // 12 bits per cell coordinate (cells are clamped to 4096 per axis), 5 for the bin, the
    // rest for the plane offset: collisions would only merge clusters, never lose a triangle.
    uint64_t k = uint64_t(c.x & 0xfff) | uint64_t(c.y & 0xfff) << 12 | uint64_t(c.z & 0xfff) << 24;
    return k | uint64_t(bin) << 36 | (uint64_t(plane) & 0x7fffff) << 41;
}

}  // namespace

ClusterSet build_clusters(const ElementSet& set, const std::vector<bool>& alone, int cells) {
    ClusterSet out;
    const size_t n = set.tris.size();
    out.tri_cluster.assign(n, -1);
    if (n == 0) return out;
    glm::dvec3 lo(set.tris[0].p[0]), hi = lo;
    for (const auto& t : set.tris)
        for (int c = 0; c < 3; ++c) {
            lo = glm::min(lo, glm::dvec3(t.p[c]));
            hi = glm::max(hi, glm::dvec3(t.p[c]));
        }
    const glm::dvec3 extent = hi - lo;
    double cell = std::max({extent.x, extent.y, extent.z}) / double(std::max(cells, 1));
    cell = cell > 0.0 ? cell : 1.0;
    const int last = std::clamp(cells, 1, 4096) - 1;  // the far corner belongs to the last cell
    out.origin = lo;
    out.cell = cell;
    std::unordered_map<uint64_t, int> ids;
    std::vector<std::vector<int>> members;
    for (size_t g = 0; g < n; ++g) {
        const auto& t = set.tris[g];
        const glm::dvec3 p0(t.p[0]), p1(t.p[1]), p2(t.p[2]);
        const glm::dvec3 cr = glm::cross(p1 - p0, p2 - p0);
        const double len = glm::length(cr);
        const bool single = (g < alone.size() && alone[g]) || !(len > 0.0);
        int id = -1;
        if (!single) {
            const glm::dvec3 nrm = cr / len, centre = (p0 + p1 + p2) / 3.0;
            const int bin = normal_bin(nrm);
            const glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((centre - lo) / cell)), 0, last);
            const int64_t plane = int64_t(std::floor(glm::dot(centre, bin_axis(bin)) / (0.125 * cell)));
            auto [it, fresh] = ids.emplace(key_of(c, bin, plane), int(members.size()));
            if (fresh) members.emplace_back();
            id = it->second;
        } else {
            id = int(members.size());
            members.emplace_back();
        }
        members[id].push_back(int(g));
        out.tri_cluster[g] = id;
    }
    out.tris.reserve(n);
    for (const auto& m : members) {
        out.parents.emplace_back(int(out.ranges.size()), 1, int(m.size()), 0);
        out.ranges.emplace_back(int(out.tris.size()), int(m.size()), 0, 0);
        out.tris.insert(out.tris.end(), m.begin(), m.end());
    }
    return out;
}

}  // namespace rb
