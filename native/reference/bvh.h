// Bounding-volume hierarchy over triangles for exact visibility in the reference solver.
// Double precision, median split on the longest centroid axis, Möller–Trumbore intersection.
// Only answers "is the open segment between two points blocked?" (any hit): that is all
// a point-to-element form factor with visibility (ray per quadrature sample) needs.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace rb::reference {

struct BvhTriangle {
    glm::dvec3 p0, p1, p2;
    int id = -1;  // caller's triangle id, used to skip the segment's own end triangles
};

class Bvh {
public:
    Bvh() = default;
    explicit Bvh(std::vector<BvhTriangle> triangles);

    // True when a triangle other than `ignore_a` / `ignore_b` crosses the segment from `a`
    // to `b` strictly inside it: parameter t in [eps, 1 - eps] with eps relative to the
    // segment length (scale-free, so a 1 mm and a 10 km scene behave the same). Both faces
    // of every triangle block; edges are inclusive so closed meshes never leak.
    bool occluded(const glm::dvec3& a, const glm::dvec3& b, int ignore_a, int ignore_b) const;

    // The segment parameter t in [eps, 1 - eps] of the nearest crossing triangle other than
    // `ignore`, or infinity (the shooter clusters' proximity probe, atlas/cluster_probe.h);
    // `hit`, where given, gets that triangle's id (-1 for none).
    double closest_hit(const glm::dvec3& a, const glm::dvec3& b, int ignore, int* hit = nullptr) const;

    size_t size() const { return m_triangles.size(); }

    static constexpr double kSegmentEpsilon = 1e-7;

private:
    struct Node {
        glm::dvec3 lo, hi;
        int first = 0;  // leaf: first triangle; inner: index of the right child (left = +1)
        int count = 0;  // > 0 for leaves
    };
    int build(int first, int count);
    bool hits(const BvhTriangle& t, const glm::dvec3& o, const glm::dvec3& d, double t0,
              double t1) const;
    double hit_t(const BvhTriangle& t, const glm::dvec3& o, const glm::dvec3& d) const;  // -1: none
    template <class Visit>
    void walk(const glm::dvec3& a, const glm::dvec3& d, Visit visit) const;

    std::vector<BvhTriangle> m_triangles;
    std::vector<Node> m_nodes;
};

}  // namespace rb::reference
