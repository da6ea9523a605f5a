#include "reference/bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rb::reference {

namespace {

constexpr int kLeafSize = 4;

glm::dvec3 centroid(const BvhTriangle& t) { return (t.p0 + t.p1 + t.p2) / 3.0; }

// Slab test of the segment o + t d, t in [t0, t1], against an axis-aligned box.
bool box_hit(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dvec3& o,
             const glm::dvec3& inv_d, double t0, double t1) {
    for (int k = 0; k < 3; ++k) {
        double a = (lo[k] - o[k]) * inv_d[k];
        double b = (hi[k] - o[k]) * inv_d[k];
        if (std::isnan(a) || std::isnan(b)) {
            // 0 * inf: the segment runs inside the slab plane; inside iff o is in the slab.
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
        }
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        if (t0 > t1) return false;
    }
    return true;
}

}  // namespace

Bvh::Bvh(std::vector<BvhTriangle> triangles) : m_triangles(std::move(triangles)) {
    if (m_triangles.empty()) return;
    m_nodes.reserve(2 * m_triangles.size() / kLeafSize + 2);
    build(0, static_cast<int>(m_triangles.size()));
}

int Bvh::build(int first, int count) {
    const int index = static_cast<int>(m_nodes.size());
    m_nodes.push_back(Node{});
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    glm::dvec3 clo = lo, chi = hi;
    for (int i = first; i < first + count; ++i) {
        const BvhTriangle& t = m_triangles[i];
        lo = glm::min(lo, glm::min(t.p0, glm::min(t.p1, t.p2)));
        hi = glm::max(hi, glm::max(t.p0, glm::max(t.p1, t.p2)));
        clo = glm::min(clo, centroid(t));
        chi = glm::max(chi, centroid(t));
    }
    m_nodes[index].lo = lo;
    m_nodes[index].hi = hi;
    const glm::dvec3 extent = chi - clo;
    int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
    if (count <= kLeafSize || extent[axis] <= 0.0) {
        m_nodes[index].first = first;
        m_nodes[index].count = count;
        return index;
    }
    // Median split: balanced depth (log2 n) whatever the triangle distribution.
    const int half = count / 2;
    auto begin = m_triangles.begin() + first;
    std::nth_element(begin, begin + half, begin + count,
                     [axis](const BvhTriangle& a, const BvhTriangle& b) {
                         return centroid(a)[axis] < centroid(b)[axis];
                     });
    build(first, half);
    const int right = build(first + half, count - half);
    m_nodes[index].first = right;
    return index;
}

// Visits the leaf triangles of every node the segment a + t d, t in [eps, t1], crosses;
// visit(triangle, d, t0, t1) may shorten t1 (a nearer hit) and returns true to stop.
template <class Visit>
void Bvh::walk(const glm::dvec3& a, const glm::dvec3& d, Visit visit) const {
    if (m_nodes.empty()) return;
    const glm::dvec3 inv_d = 1.0 / d;
    const double t0 = kSegmentEpsilon;
    double t1 = 1.0 - kSegmentEpsilon;
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = m_nodes[stack[--top]];
        if (!box_hit(node.lo, node.hi, a, inv_d, t0, t1)) continue;
        if (node.count > 0) {
            for (int i = node.first; i < node.first + node.count; ++i)
                if (visit(m_triangles[i], d, t0, t1)) return;
            continue;
        }
        const int left = static_cast<int>(&node - m_nodes.data()) + 1;
        stack[top++] = node.first;
        stack[top++] = left;
    }
}

double Bvh::closest_hit(const glm::dvec3& a, const glm::dvec3& b, int ignore, int* hit) const {
    double best = std::numeric_limits<double>::infinity();
    int id = -1;
    walk(a, b - a, [&](const BvhTriangle& t, const glm::dvec3& d, double t0, double& t1) {
        if (t.id == ignore) return false;
        const double th = hit_t(t, a, d);
        if (th >= t0 && th <= t1) {
            t1 = best = th;  // later boxes must beat it
            id = t.id;
        }
        return false;
    });
    if (hit) *hit = id;
    return best;
}

double Bvh::hit_t(const BvhTriangle& t, const glm::dvec3& o, const glm::dvec3& d) const {
    const glm::dvec3 e1 = t.p1 - t.p0, e2 = t.p2 - t.p0;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) return -1.0;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - t.p0;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return -1.0;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0) return -1.0;
    return glm::dot(e2, q) * inv;
}

// Möller–Trumbore (1997), two-sided, edges inclusive (hit_t above).
bool Bvh::hits(const BvhTriangle& t, const glm::dvec3& o, const glm::dvec3& d, double t0,
               double t1) const {
    const double tt = hit_t(t, o, d);
    return tt >= t0 && tt <= t1;
}

bool Bvh::occluded(const glm::dvec3& a, const glm::dvec3& b, int ignore_a, int ignore_b) const {
    bool blocked = false;
    walk(a, b - a, [&](const BvhTriangle& t, const glm::dvec3& d, double t0, double& t1) {
        if (t.id == ignore_a || t.id == ignore_b) return false;
        return blocked = hits(t, a, d, t0, t1);  // any hit ends the walk
    });
    return blocked;
}

}  // namespace rb::reference
