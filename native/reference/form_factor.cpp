#include "reference/form_factor.h"

#include <algorithm>
#include <cmath>

#include "reference/bvh.h"
#include "reference/refine.h"

namespace rb::reference {

namespace {

constexpr double kPi = 3.14159265358979323846;
// A receiver closer than this (relative to the source's diameter) to the source plane is
// moved onto the front side by that much: the form factor is continuous from the front, and
// Lambert's formula needs x off the source's plane (edges through x have no defined plane).
constexpr double kContactOffset = 1e-9;

double diameter(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    return std::sqrt(std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b),
                               glm::dot(a - c, a - c)}));
}

// Sutherland–Hodgman against the half-space n·(v - x) >= 0. A triangle gives at most 4.
int clip_to_horizon(const glm::dvec3 in[3], const glm::dvec3& x, const glm::dvec3& n,
                    glm::dvec3 out[4]) {
    int count = 0;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3& a = in[k];
        const glm::dvec3& b = in[(k + 1) % 3];
        const double ha = glm::dot(n, a - x), hb = glm::dot(n, b - x);
        if (ha >= 0.0) out[count++] = a;
        if ((ha >= 0.0) != (hb >= 0.0)) {
            const double t = ha / (ha - hb);
            out[count++] = a + t * (b - a);
        }
    }
    return count;
}

// Shared quadrature; `visible(y)` says whether cell centroid y is seen from the receiver.
// Each cell contributes its exact unoccluded form factor times the visibility of its
// centroid. When every cell is visible the exact value of the whole element is used: the
// row sums Σ_j F_ij of an unoccluded closed scene are then 1 to round-off, which a closed
// room at ρ = 0.999 needs (an excess δ in the row sum becomes a relative error ρδ/(1-ρ) in B).
template <class Visible>
double quadrature(const Receiver& r, const SourceTriangle& s, int m, Visible&& visible) {
    if (s.area <= 0.0 || m < 1) return 0.0;
    const double diam = diameter(s.q0, s.q1, s.q2);
    if (glm::dot(s.normal, r.x - s.q0) < 0.0) return 0.0;  // receiver behind the source
    auto height = [&](const glm::dvec3& p) { return glm::dot(r.n, p - r.x); };
    const double hmax = std::max({height(s.q0), height(s.q1), height(s.q2)});
    if (hmax <= 1e-12 * diam) return 0.0;  // source below (or in) the receiver's horizon
    const double cell_area = s.area / double(m * m);
    bool all_visible = true;
    double partial = 0.0;
    refine_triangle(s.q0, s.q1, s.q2, m,
                    [&](int, const glm::dvec3& c0, const glm::dvec3& c1, const glm::dvec3& c2) {
        if (std::max({height(c0), height(c1), height(c2)}) <= 0.0) return;  // below horizon
        if (visible((c0 + c1 + c2) / 3.0)) {
            partial += point_triangle_form_factor(r.x, r.n,
                                                  SourceTriangle{c0, c1, c2, s.normal, cell_area,
                                                                 s.triangle});
        } else {
            all_visible = false;
        }
    });
    return all_visible ? point_triangle_form_factor(r.x, r.n, s) : partial;
}

}  // namespace

SourceTriangle make_source(const glm::dvec3& q0, const glm::dvec3& q1, const glm::dvec3& q2,
                           int triangle) {
    SourceTriangle s{q0, q1, q2, glm::dvec3(0.0), 0.0, triangle};
    const glm::dvec3 c = glm::cross(q1 - q0, q2 - q0);
    const double len = glm::length(c);
    if (len > 0.0 && std::isfinite(len)) {
        s.normal = c / len;
        s.area = 0.5 * len;
    }
    return s;
}

double point_triangle_form_factor(const glm::dvec3& x_in, const glm::dvec3& n,
                                  const SourceTriangle& s) {
    if (s.area <= 0.0) return 0.0;
    const double diam = diameter(s.q0, s.q1, s.q2);
    const double dist = glm::dot(s.normal, x_in - s.q0);
    if (dist < 0.0) return 0.0;
    glm::dvec3 x = x_in;
    if (dist < kContactOffset * diam) x += s.normal * (kContactOffset * diam - dist);
    const glm::dvec3 tri[3] = {s.q0, s.q1, s.q2};
    glm::dvec3 poly[4];
    const int count = clip_to_horizon(tri, x, n, poly);
    if (count < 3) return 0.0;
    double sum = 0.0;
    for (int k = 0; k < count; ++k) {
        const glm::dvec3 a = poly[k] - x, b = poly[(k + 1) % count] - x;
        const glm::dvec3 c = glm::cross(a, b);
        const double sin_len = glm::length(c);
        if (sin_len == 0.0) continue;  // edge seen end-on: subtends no angle
        const double theta = std::atan2(sin_len, glm::dot(a, b));
        sum += theta * glm::dot(n, c) / sin_len;
    }
    // The sign only reflects the winding as seen from x; after clipping the projected solid
    // angle is non-negative.
    return std::min(1.0, std::fabs(sum) / (2.0 * kPi));
}

double element_form_factor(const Receiver& r, const SourceTriangle& s, int m, const Bvh& bvh) {
    return quadrature(r, s, m, [&](const glm::dvec3& y) {
        return !bvh.occluded(r.x, y, r.triangle, s.triangle);
    });
}

double element_form_factor_unoccluded(const Receiver& r, const SourceTriangle& s, int m) {
    return quadrature(r, s, m, [](const glm::dvec3&) { return true; });
}

}  // namespace rb::reference
