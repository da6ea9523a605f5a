// Unit tests of the reference solver's pieces: BVH visibility, the exact point-to-triangle
// form factor, and the element quadrature (near field included).
#include <gtest/gtest.h>

#include <cmath>

#include "reference/bvh.h"
#include "reference/form_factor.h"

using namespace rb::reference;
using glm::dvec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Closed form, point at height c below the corner of an a×b parallel rectangle (Howell C-11),
// odd in a and in b so signed rectangles combine.
double corner_ff(double a, double b, double c) {
    const double x = a / c, y = b / c;
    const double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
}

// Unit square [0,1]² at height c facing down, as two source triangles.
double square_ff(const dvec3& x, double c, int m, bool exact) {
    const dvec3 p0(0, 0, c), p1(1, 0, c), p2(1, 1, c), p3(0, 1, c);
    // Wound so the normal points down (-z), towards the receiver.
    const SourceTriangle s1 = make_source(p0, p2, p1, 1), s2 = make_source(p0, p3, p2, 2);
    const Receiver r{x, dvec3(0, 0, 1), 0};
    if (exact) return point_triangle_form_factor(r.x, r.n, s1) + point_triangle_form_factor(r.x, r.n, s2);
    return element_form_factor_unoccluded(r, s1, m) + element_form_factor_unoccluded(r, s2, m);
}

double square_closed_form(double x, double y, double c) {
    return corner_ff(1 - x, 1 - y, c) - corner_ff(-x, 1 - y, c) - corner_ff(1 - x, -y, c) +
           corner_ff(-x, -y, c);
}

}  // namespace

TEST(ReferenceBvh, SegmentBlockedOnlyByOthers) {
    std::vector<BvhTriangle> tris;
    for (int i = 0; i < 50; ++i) {  // a stack of small triangles along x, one big at z = 1
        const double x = i * 2.0;
        tris.push_back({dvec3(x, 0, 0), dvec3(x + 1, 0, 0), dvec3(x, 1, 0), i});
    }
    tris.push_back({dvec3(-10, -10, 1), dvec3(10, -10, 1), dvec3(-10, 10, 1), 99});
    Bvh bvh(tris);
    EXPECT_TRUE(bvh.occluded(dvec3(-1, -1, 0.5), dvec3(-1, -1, 2), -1, -1));
    EXPECT_FALSE(bvh.occluded(dvec3(-1, -1, 0.5), dvec3(-1, -1, 2), 99, -1));
    EXPECT_TRUE(bvh.occluded(dvec3(40.2, 0.2, -1), dvec3(40.2, 0.2, 0.5), -1, -1));
    EXPECT_FALSE(bvh.occluded(dvec3(41.2, 0.2, -1), dvec3(41.2, 0.2, 0.5), -1, -1));  // gap
    // Endpoints on a triangle are not hits (t in [eps, 1-eps]).
    EXPECT_FALSE(bvh.occluded(dvec3(0.2, 0.2, 0), dvec3(0.2, 0.2, 0.9), -1, -1));
    // A shared edge is inclusive: no leak between the two halves of a quad.
    Bvh quad({{dvec3(0, 0, 0), dvec3(1, 0, 0), dvec3(1, 1, 0), 0},
              {dvec3(0, 0, 0), dvec3(1, 1, 0), dvec3(0, 1, 0), 1}});
    EXPECT_TRUE(quad.occluded(dvec3(0.5, 0.5, -1), dvec3(0.5, 0.5, 1), -1, -1));
}

TEST(ReferenceFormFactor, ExactMatchesParallelRectangleClosedForm) {
    for (double c : {0.05, 0.3, 1.0, 4.0})
        for (dvec3 x : {dvec3(0.5, 0.5, 0), dvec3(0.1, 0.8, 0), dvec3(-0.7, 1.3, 0), dvec3(1, 0, 0)}) {
            const double want = square_closed_form(x.x, x.y, c);
            EXPECT_NEAR(square_ff(x, c, 0, true), want, 1e-12 + 1e-10 * want) << c;
        }
}

TEST(ReferenceFormFactor, UnoccludedQuadratureIsExactAtAnyDistance) {
    for (double c : {1e-4, 0.01, 0.1, 1.0, 10.0}) {
        const dvec3 x(0.3, 0.6, 0);
        const double want = square_closed_form(x.x, x.y, c);
        EXPECT_NEAR(square_ff(x, c, 4, false), want, 1e-10 * want) << "height " << c;
    }
}

TEST(ReferenceFormFactor, ClippedAtHorizonAndBehind) {
    // A vertical unit square standing on the receiver plane, x at its foot: half of the
    // square's projected solid angle is not cut, the value must be finite, in (0, 0.5], and
    // continuous as x moves away (the d → 0 case of eq. 2).
    const SourceTriangle a = make_source(dvec3(0, 0, 0), dvec3(0, 1, 0), dvec3(0, 1, 1), 1);
    const SourceTriangle b = make_source(dvec3(0, 0, 0), dvec3(0, 1, 1), dvec3(0, 0, 1), 2);
    ASSERT_GT(a.normal.x, 0.0);
    const dvec3 n(0, 0, 1);
    auto f = [&](const dvec3& x) {
        return point_triangle_form_factor(x, n, a) + point_triangle_form_factor(x, n, b);
    };
    const double contact = f(dvec3(0, 0.5, 0)), near = f(dvec3(1e-6, 0.5, 0));
    EXPECT_TRUE(std::isfinite(contact));
    EXPECT_GT(contact, 0.3);
    EXPECT_LE(contact, 0.5);
    EXPECT_NEAR(contact, near, 1e-5);
    EXPECT_EQ(f(dvec3(-0.5, 0.5, 0.5)), 0.0);  // behind the source
    // Tilted receiver below the square's bottom: partly clipped, still finite and positive.
    EXPECT_GT(point_triangle_form_factor(dvec3(0.5, 0.5, 0.2), glm::normalize(dvec3(-1, 0, -1)), a), 0.0);
}

TEST(ReferenceFormFactor, QuadratureRespectsVisibility) {
    const SourceTriangle s = make_source(dvec3(-1, -1, 1), dvec3(-1, 1, 1), dvec3(1, -1, 1), 1);
    const Receiver r{dvec3(-0.4, -0.4, 0), dvec3(0, 0, 1), 0};
    Bvh empty;
    // An occluder larger than the source halfway: all rays blocked.
    Bvh blocker({{dvec3(-5, -5, 0.5), dvec3(5, -5, 0.5), dvec3(0, 5, 0.5), 7}});
    const double open = element_form_factor(r, s, 4, empty);
    EXPECT_NEAR(open, element_form_factor_unoccluded(r, s, 4), 1e-15);
    EXPECT_GT(open, 0.05);
    EXPECT_EQ(element_form_factor(r, s, 4, blocker), 0.0);
}
