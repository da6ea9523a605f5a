// Regular refinement of a triangle into n×n congruent sub-triangles: the element mesh of the
// reference solver and the source quadrature cells both come from it.
#pragma once

namespace rb::reference {

// Calls fn(k, q0, q1, q2) for the n² sub-triangles (k = 0 .. n²-1) of (p0, p1, p2), with the
// corner grid p(a, b) = p0 + a/n (p1 - p0) + b/n (p2 - p0). Every sub-triangle keeps the
// parent's winding, so its geometric normal is the parent's. T is any affine type
// (glm::dvec2 for barycentric coordinates, glm::dvec3 for positions).
template <class T, class Fn>
void refine_triangle(const T& p0, const T& p1, const T& p2, int n, Fn&& fn) {
    const T e1 = (p1 - p0) / double(n), e2 = (p2 - p0) / double(n);
    auto at = [&](int a, int b) { return p0 + double(a) * e1 + double(b) * e2; };
    int k = 0;
    for (int a = 0; a < n; ++a) {
        for (int b = 0; a + b < n; ++b) {
            fn(k++, at(a, b), at(a + 1, b), at(a, b + 1));  // "upright" cell
            if (a + b < n - 1) fn(k++, at(a + 1, b), at(a + 1, b + 1), at(a, b + 1));
        }
    }
}

}  // namespace rb::reference
