#include "atlas/cluster_probe.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>

#include "reference/bvh.h"

namespace rb {
namespace {

constexpr double k_near_radii = 2.0;  // split when the nearest tenth of the rays ends closer
constexpr int k_near_share = 32;      // ... the rays / k_near_share-th nearest hit (2 of 64:
                                      // a cluster that sees a wall in a few rays is near it)

// Apertures (the ground outside a window, lighting the room through it): a cluster shoots
// from one point with that point's visibility, and through an opening the light that point
// sees pass is not what the rest of the cluster sees (tests/bench/aperture_visibility.py: a
// 5 m ground cluster sends 1.24x the exact power through the open scene's windows, 1.25 m
// ones 1.08x). Where the light escapes (capture below k_open_capture: a closed room never
// splits this way) and more than k_aperture_share of the surfaces one member point's rays
// reach are hidden from another member point, the cluster is split, up to
// k_aperture_levels times (5 m -> 1.25 m cells), whatever cluster_splits says. Open scene at
// 51 k, converged ceiling against Cycles: +9.2% unsplit; share 0.15: +7.2% (186 clusters,
// 152 before); 0.05: +3.9% (212); 0.05 with 3 levels: +4.1% (260).
constexpr float k_open_capture = 0.9f;
constexpr double k_aperture_share = 0.05;
constexpr int k_aperture_levels = 2;

glm::dvec3 corner(const GpuTri& t, int c) { return glm::dvec3(t.p[c]); }

void frame(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v) {
    u = std::fabs(n.x) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    u = glm::normalize(glm::cross(u, n));
    v = glm::cross(n, u);
}

struct Work {
    std::vector<int> tris;
    int level = 0;
};

struct Probe {
    float capture = 1.0f;
    double near = std::numeric_limits<double>::infinity();  // the k-th nearest hit distance
    double radius = 0.0;
    double hidden = 0.0;  // share of the hits another member point does not see (apertures)
    std::vector<int> seen;  // per ray that hit a triangle's front face: that triangle
};

Probe probe(const ElementSet& set, const reference::Bvh& bvh, const std::vector<int>& tris, double reach,
            int rays, uint32_t seed) {
    Probe p;
    std::vector<double> cdf(tris.size());
    double total = 0.0;
    glm::dvec3 centre(0.0);
    for (size_t i = 0; i < tris.size(); ++i) {
        const GpuTri& t = set.tris[size_t(tris[i])];
        const double a = 0.5 * glm::length(glm::cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0)));
        total += a;
        cdf[i] = total;
        centre += a * (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
    }
    if (!(total > 0.0)) return p;
    centre /= total;
    for (int g : tris)
        for (int c = 0; c < 3; ++c) p.radius = std::max(p.radius, glm::length(corner(set.tris[size_t(g)], c) - centre));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<double> hits;
    struct Hit {
        glm::dvec3 at;
        int from;  // the ray's origin, as an index into `origins`
    };
    std::vector<Hit> hit_points;
    std::vector<std::pair<glm::dvec3, glm::dvec3>> origins;  // (point, normal)
    std::vector<int> origin_tri;
    for (int k = 0; k < rays; ++k) {
        const size_t i = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), uni(rng) * total) - cdf.begin()),
                                  cdf.size() - 1);
        const int g = tris[i];
        const GpuTri& t = set.tris[size_t(g)];
        const glm::dvec3 a = corner(t, 0), b = corner(t, 1), d = corner(t, 2);
        glm::dvec3 n = glm::cross(b - a, d - a);
        if (glm::dot(n, n) <= 0.0) continue;
        n = glm::normalize(n);
        double s = uni(rng), q = uni(rng);
        if (s + q > 1.0) s = 1.0 - s, q = 1.0 - q;
        // Lifted off the plane a little, so coplanar neighbours never catch a grazing ray.
        const glm::dvec3 x = a + s * (b - a) + q * (d - a) + 1e-6 * reach * n;
        const double r = std::sqrt(uni(rng)), phi = 6.283185307179586 * uni(rng);  // Malley
        glm::dvec3 u, v;
        frame(n, u, v);
        const glm::dvec3 dir = r * std::cos(phi) * u + r * std::sin(phi) * v + std::sqrt(std::max(0.0, 1.0 - r * r)) * n;
        int hit_tri = -1;
        const double th = bvh.closest_hit(x, x + reach * dir, g, &hit_tri);
        origins.emplace_back(x, n);
        origin_tri.push_back(g);
        if (std::isfinite(th)) {
            hits.push_back(th * reach);
            hit_points.push_back({x + th * reach * dir, int(origins.size()) - 1});
            // Only a front face sends its light back along the ray (surfaces are one-sided).
            const GpuTri& h = set.tris[size_t(hit_tri)];
            if (glm::dot(glm::cross(corner(h, 1) - corner(h, 0), corner(h, 2) - corner(h, 0)), dir) < 0.0)
                p.seen.push_back(hit_tri);
        }
    }
    // Each hit seen from another ray's origin (half the rays on): hidden there means the
    // cluster's members do not share their view.
    size_t tested = 0, hidden = 0;
    for (const Hit& h : hit_points) {
        const size_t o = (size_t(h.from) + origins.size() / 2) % origins.size();
        const auto& [y, ny] = origins[o];
        if (o == size_t(h.from) || glm::dot(ny, h.at - y) <= 0.0) continue;  // behind that member
        ++tested;
        if (bvh.occluded(y, h.at, origin_tri[o], -1)) ++hidden;
    }
    p.hidden = tested > 0 ? double(hidden) / double(tested) : 0.0;
    p.capture = std::clamp(float(hits.size()) / float(std::max(rays, 1)), 0.02f, 1.0f);
    const size_t k = size_t(std::max(1, rays / k_near_share));
    if (hits.size() >= k) {
        std::nth_element(hits.begin(), hits.begin() + long(k - 1), hits.end());
        p.near = hits[k - 1];
    }
    return p;
}

// The members of a cluster by the half-size cell of their centroid.
std::vector<std::vector<int>> split(const ElementSet& set, const ClusterSet& c, const Work& w) {
    const double cell = c.cell / double(1 << (w.level + 1));
    std::map<uint64_t, std::vector<int>> parts;
    for (int g : w.tris) {
        const GpuTri& t = set.tris[size_t(g)];
        const glm::dvec3 centre = (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
        const glm::ivec3 q = glm::max(glm::ivec3(glm::floor((centre - c.origin) / cell)), 0);
        parts[uint64_t(q.x & 0x1fffff) | uint64_t(q.y & 0x1fffff) << 21 | uint64_t(q.z & 0x1fffff) << 42].push_back(g);
    }
    std::vector<std::vector<int>> out;
    for (auto& [k, v] : parts) out.push_back(std::move(v));
    return out;
}

// Splits one parent cluster where it is near what it lights; appends its children (contiguous).
void refine(const ElementSet& set, const reference::Bvh& bvh, const ClusterSet& base, std::vector<int> tris,
            float far, int max_splits, int rays, uint32_t& seed, ClusterProbe& out,
            std::vector<std::vector<int>>& seen) {
    ClusterSet& res = out.clusters;
    const int first_child = int(res.ranges.size());
    const int count = int(tris.size());
    std::vector<Work> work{{std::move(tris), 0}};
    while (!work.empty()) {
        Work w = std::move(work.back());
        work.pop_back();
        const Probe p = probe(set, bvh, w.tris, double(far), rays, seed++ * 2654435761u);
        const bool near = w.level < max_splits && p.near < k_near_radii * p.radius;
        const bool aperture = w.level < k_aperture_levels && p.capture < k_open_capture && p.hidden > k_aperture_share;
        if (w.tris.size() > 1 && (near || aperture)) {
            ++out.splits;
            for (auto& part : split(set, base, w)) work.push_back({std::move(part), w.level + 1});
            continue;
        }
        const int id = int(res.ranges.size());
        res.ranges.emplace_back(int(res.tris.size()), int(w.tris.size()), 0, 0);
        for (int g : w.tris) {
            res.tris.push_back(g);
            res.tri_cluster[size_t(g)] = id;
        }
        out.capture.push_back(p.capture);
        seen.push_back(p.seen);
    }
    res.parents.emplace_back(first_child, int(res.ranges.size()) - first_child, count, 0);
}

}  // namespace

ClusterProbe probe_clusters(const ElementSet& set, ClusterSet clusters, const std::vector<bool>& occludes, float far,
                            int max_splits, int rays) {
    ClusterProbe out;
    if (clusters.ranges.empty()) {
        out.clusters = std::move(clusters);
        return out;
    }
    std::vector<reference::BvhTriangle> tris;  // what blocks: not the calculation surfaces
    tris.reserve(set.tris.size());
    for (size_t g = 0; g < set.tris.size(); ++g)
        if (g >= occludes.size() || occludes[g])
            tris.push_back({corner(set.tris[g], 0), corner(set.tris[g], 1), corner(set.tris[g], 2), int(g)});
    const reference::Bvh bvh(std::move(tris));
    out.clusters.origin = clusters.origin;
    out.clusters.cell = clusters.cell;
    out.clusters.tri_cluster.assign(set.tris.size(), -1);
    uint32_t seed = 12345u;
    std::vector<std::vector<int>> seen;  // per refined cluster: the front faces its rays hit
    for (const auto& r : clusters.ranges)
        refine(set, bvh, clusters, std::vector<int>(clusters.tris.begin() + r.x, clusters.tris.begin() + r.x + r.y),
               far, max_splits, rays, seed, out, seen);
    // The triangles hit, as the refined clusters they fall in.
    out.rays = rays;
    out.sight_first.assign(1, 0);
    for (const auto& tris_hit : seen) {
        std::map<int, int> count;
        for (int g : tris_hit)
            if (const int c = out.clusters.tri_cluster[size_t(g)]; c >= 0) ++count[c];
        for (const auto& [c, n] : count) out.sight.emplace_back(c, n);
        out.sight_first.push_back(int(out.sight.size()));
    }
    return out;
}

}  // namespace rb
