// Point-to-triangle form factors for the reference solver.
//   F(x → A) = ∫_A V(x,y) cosθx cosθy / (π r²) dA_y           (differential-to-area form factor)
// Two building blocks: the exact unoccluded value for a triangle (Lambert's contour formula,
// after clipping the triangle to the receiver's upper half-space), and the quadrature over an
// element with one visibility ray per cell. Using the exact cell value rather than the point
// kernel cosθx cosθy/(π r²) keeps F finite and accurate as r → 0 (the d → 0 case of the
// paper's eq. 2, where the disc approximation breaks down).
#pragma once

#include <glm/glm.hpp>

namespace rb::reference {

class Bvh;

// A receiving point: position, unit normal (the shading normal where one is given) and the
// triangle it lies on (skipped by visibility rays).
struct Receiver {
    glm::dvec3 x{0.0}, n{0.0, 0.0, 1.0};
    int triangle = -1;
};

// An emitting (source) triangle, Lambertian from the side of its geometric normal.
struct SourceTriangle {
    glm::dvec3 q0, q1, q2;
    glm::dvec3 normal{0.0};  // unit geometric normal, (q1-q0)×(q2-q0) direction
    double area = 0.0;
    int triangle = -1;  // scene triangle it belongs to (skipped by visibility rays)
};

SourceTriangle make_source(const glm::dvec3& q0, const glm::dvec3& q1, const glm::dvec3& q2,
                           int triangle);

// Exact unoccluded F(x → triangle) for the receiver plane through x with normal n. Zero when x
// is behind the source or the source is below the receiver's horizon; clipped when it crosses
// it. Lambert (1760): F = 1/(2π) |Σ_k θ_k n·ĝ_k|, ĝ_k the unit normal of the plane through x
// and edge k, θ_k the angle the edge subtends.
double point_triangle_form_factor(const glm::dvec3& x, const glm::dvec3& n,
                                  const SourceTriangle& s);

// F(x → s) with visibility: s is refined into m×m cells; each cell contributes its exact
// unoccluded form factor times the visibility of its centroid (one ray, BVH). Exact for any
// distance (r → 0 included) when nothing occludes; visibility is the only sampled quantity.
double element_form_factor(const Receiver& r, const SourceTriangle& s, int m, const Bvh& bvh);

// Same without visibility (for tests of the quadrature itself).
double element_form_factor_unoccluded(const Receiver& r, const SourceTriangle& s, int m);

}  // namespace rb::reference
