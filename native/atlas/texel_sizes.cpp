#include "atlas/texel_sizes.h"

#include <algorithm>
#include <cmath>

namespace rb {

TexelSizes texel_sizes(const ElementSet& set, const Scene& scene) {
    std::vector<double> edge;
    edge.reserve(set.tris.size());
    for (size_t i = 0; i < set.tris.size(); ++i) {
        if (scene.meshes[size_t(set.tri_refs[i].mesh)].tile_size > 0) continue;
        const GpuTri& t = set.tris[i];
        const double a = glm::length(glm::cross(glm::vec3(t.texel_x), glm::vec3(t.texel_y)));
        if (a > 0.0 && std::isfinite(a)) edge.push_back(std::sqrt(a));
    }
    TexelSizes out;
    if (edge.empty()) return out;
    auto mid = edge.begin() + std::ptrdiff_t(edge.size() / 2);
    std::nth_element(edge.begin(), mid, edge.end());
    out.median = *mid;
    const auto [lo, hi] = std::minmax_element(edge.begin(), edge.end());
    out.min = *lo;
    out.max = *hi;
    return out;
}

}  // namespace rb
