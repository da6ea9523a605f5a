#include "atlas/cluster_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rb {

ClusterFrame cluster_frame(const ElementSet& set, const ClusterSet& clusters, int c) {
    const glm::ivec4 r = clusters.ranges[size_t(c)];
    glm::dvec3 normal(0.0), centre(0.0);
    double area = 0.0;
    for (int k = r.x; k < r.x + r.y; ++k) {
        const GpuTri& t = set.tris[size_t(clusters.tris[size_t(k)])];
        const glm::dvec3 a(t.p[0]), b(t.p[1]), d(t.p[2]);
        const glm::dvec3 n = glm::cross(b - a, d - a);  // twice the area, along the normal
        normal += n;
        area += 0.5 * glm::length(n);
        centre += 0.5 * glm::length(n) * (a + b + d) / 3.0;
    }
    const double len = glm::length(normal);
    if (!(area > 0.0) || !(len > 0.0)) return {};
    normal /= len;
    centre /= area;
    const glm::dvec3 e1 = glm::normalize(std::abs(normal.x) < 0.9 ? glm::cross(normal, glm::dvec3(1, 0, 0))
                                                                 : glm::cross(normal, glm::dvec3(0, 1, 0)));
    const glm::dvec3 e2 = glm::cross(normal, e1);
    constexpr double inf = std::numeric_limits<double>::infinity();
    glm::dvec2 lo(inf), hi(-inf);
    for (int k = r.x; k < r.x + r.y; ++k)
        for (const auto& p : set.tris[size_t(clusters.tris[size_t(k)])].p) {
            const glm::dvec3 d = glm::dvec3(p) - centre;
            const glm::dvec2 q(glm::dot(d, e1), glm::dot(d, e2));
            lo = glm::min(lo, q);
            hi = glm::max(hi, q);
        }
    const glm::dvec2 size = hi - lo;
    if (!(size.x > 0.0) || !(size.y > 0.0)) return {};
    ClusterFrame f;
    f.origin = glm::vec3(centre + lo.x * e1 + lo.y * e2);
    f.u = glm::vec3(e1 / size.x);
    f.v = glm::vec3(e2 / size.y);
    f.valid = true;
    return f;
}

}  // namespace rb
