#include "atlas/capture_prior.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "reference/bvh.h"

namespace rb {
namespace {

glm::dvec3 corner(const GpuTri& t, int c) { return glm::dvec3(t.p[c]); }

// A right-handed frame around n (n the third axis).
void frame(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v) {
    u = std::fabs(n.x) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    u = glm::normalize(glm::cross(u, n));
    v = glm::cross(n, u);
}

}  // namespace

std::vector<float> cluster_capture_prior(const ElementSet& set, const ClusterSet& clusters, float far, int rays) {
    std::vector<float> out(clusters.ranges.size(), 1.0f);
    if (clusters.ranges.empty() || rays <= 0) return out;
    std::vector<reference::BvhTriangle> tris(set.tris.size());
    for (size_t g = 0; g < set.tris.size(); ++g)
        tris[g] = {corner(set.tris[g], 0), corner(set.tris[g], 1), corner(set.tris[g], 2), int(g)};
    const reference::Bvh bvh(std::move(tris));
    const double reach = double(far);
    for (size_t c = 0; c < clusters.ranges.size(); ++c) {
        const glm::ivec4 r = clusters.ranges[c];
        // Area-weighted choice of the member a ray starts from.
        std::vector<double> cdf(size_t(r.y));
        double total = 0.0;
        for (int i = 0; i < r.y; ++i) {
            const GpuTri& t = set.tris[size_t(clusters.tris[size_t(r.x + i)])];
            total += 0.5 * glm::length(glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0)));
            cdf[size_t(i)] = total;
        }
        if (!(total > 0.0)) continue;
        std::mt19937 rng(uint32_t(c) * 2654435761u + 12345u);  // deterministic per cluster
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        int hits = 0;
        for (int k = 0; k < rays; ++k) {
            const size_t i = size_t(std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total) - cdf.begin());
            const int g = clusters.tris[size_t(r.x) + std::min(i, cdf.size() - 1)];
            const GpuTri& t = set.tris[size_t(g)];
            const glm::dvec3 a = corner(t, 0), b = corner(t, 1), d = corner(t, 2);
            glm::dvec3 n = glm::cross(b - a, d - a);
            if (glm::dot(n, n) <= 0.0) continue;
            n = glm::normalize(n);
            double s = uni(rng), q = uni(rng);
            if (s + q > 1.0) s = 1.0 - s, q = 1.0 - q;
            // Lifted off the plane a little, so coplanar neighbours never catch a grazing ray.
            const glm::dvec3 x = a + s * (b - a) + q * (d - a) + 1e-6 * reach * n;
            // Cosine-distributed direction (Malley): a uniform point on the disc, lifted.
            const double rad = std::sqrt(uni(rng)), phi = 6.283185307179586 * uni(rng);
            glm::dvec3 u, v;
            frame(n, u, v);
            const glm::dvec3 dir = rad * std::cos(phi) * u + rad * std::sin(phi) * v +
                                   std::sqrt(std::max(0.0, 1.0 - rad * rad)) * n;
            if (bvh.occluded(x, x + reach * dir, g, -1)) ++hits;
        }
        out[c] = std::clamp(float(hits) / float(rays), 0.02f, 1.0f);
    }
    return out;
}

}  // namespace rb
