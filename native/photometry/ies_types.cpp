// LM-63 photometric Types B and A converted into the CIE C-γ system by rotating direction
// vectors (DESIGN.md: "types A/B are converted, not relabelled").
//
// Frames. C-γ luminaire frame (DESIGN.md): z up, nadir −z is γ = 0, C = 0 along +x, C
// counter-clockwise seen from above:  d = (sinγ cosC, sinγ sinC, −cosγ).
// Type B (CIE B-β, IFC IfcLightDistributionCurveEnum): the polar axis is horizontal (+y here);
// the vertical angle V turns the measuring plane about that axis, the horizontal angle H is
// measured inside the plane (so H = ±90 are the poles); H = V = 0 is the beam axis, which
// IFC puts at the bottom (B0 at nadir), so the converted beam points at γ = 0 and the user
// aims it with the luminaire orientation. Positive V turns towards +x (C0), positive H
// towards −y (clockwise seen from above, FORMATS.md 2.2):
//   d_B(H, V) = cosH·(sinV, 0, −cosV) + sinH·(0, −1, 0).
// Type A is Type B rotated 90° counter-clockwise about z (IFC): d_A = Rz(90°)·d_B, polar axis
// along −x. A horizontal range starting at 0 means the lateral halves mirror (H → |H|); a
// vertical range starting at 0 mirrors V the same way.
#include <algorithm>
#include <cmath>

#include "photometry/detail.h"

namespace rb::photometry_detail {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct AbGrid {
    const std::vector<double>& h;
    const std::vector<double>& v;
    const std::vector<double>& cd;  // row = horizontal angle

    // Bilinear in (H, V); zero outside the measured ranges.
    double sample(double hd, double vd) const {
        if (h.front() >= 0.0) hd = std::fabs(hd);
        if (v.front() >= 0.0) vd = std::fabs(vd);
        size_t a0 = 0, a1 = 0, b0 = 0, b1 = 0;
        double ta = 0, tb = 0;
        if (!bracket(h, hd, a0, a1, ta) || !bracket(v, vd, b0, b1, tb)) return 0.0;
        const size_t nv = v.size();
        const double lo = cd[a0 * nv + b0] * (1 - tb) + cd[a0 * nv + b1] * tb;
        const double hi = cd[a1 * nv + b0] * (1 - tb) + cd[a1 * nv + b1] * tb;
        return lo * (1 - ta) + hi * ta;
    }
    static bool bracket(const std::vector<double>& a, double x, size_t& i0, size_t& i1,
                        double& t) {
        const double eps = 1e-9;
        if (x < a.front() - eps || x > a.back() + eps) return false;
        x = std::clamp(x, a.front(), a.back());
        if (a.size() == 1) { i0 = i1 = 0; t = 0; return true; }
        const auto it = std::upper_bound(a.begin(), a.end(), x);
        i1 = it == a.end() ? a.size() - 1 : static_cast<size_t>(it - a.begin());
        i0 = i1 - 1;
        t = (x - a[i0]) / (a[i1] - a[i0]);
        return true;
    }
};

// Output step: the finest spacing in the file, kept within [0.5°, 5°] so that an irregular
// file neither blurs nor explodes the grid.
double output_step(const std::vector<double>& h, const std::vector<double>& v) {
    double step = 5.0;
    for (const auto* a : {&h, &v})
        for (size_t i = 1; i < a->size(); ++i) step = std::min(step, (*a)[i] - (*a)[i - 1]);
    step = std::max(step, 0.5);
    return 180.0 / std::ceil(180.0 / step);  // divides 180 (and 360) evenly
}

}  // namespace

void convert_type_ab(int photometric_type, const std::vector<double>& h_deg,
                     const std::vector<double>& v_deg, const std::vector<double>& candela,
                     Photometry& p) {
    const AbGrid grid{h_deg, v_deg, candela};
    const double step = output_step(h_deg, v_deg);
    const int ng = static_cast<int>(std::lround(180.0 / step)) + 1;
    const int nc = static_cast<int>(std::lround(360.0 / step));
    p.gamma_deg.resize(static_cast<size_t>(ng));
    p.c_deg.resize(static_cast<size_t>(nc));
    for (int i = 0; i < ng; ++i) p.gamma_deg[static_cast<size_t>(i)] = i * step;
    for (int j = 0; j < nc; ++j) p.c_deg[static_cast<size_t>(j)] = j * step;
    p.candela.assign(static_cast<size_t>(ng) * nc, 0.0);
    for (int j = 0; j < nc; ++j) {
        for (int i = 0; i < ng; ++i) {
            const double g = i * step * kDeg, c = j * step * kDeg;
            double x = std::sin(g) * std::cos(c), y = std::sin(g) * std::sin(c);
            const double z = -std::cos(g);
            if (photometric_type == 3) {  // undo Rz(90°): (x, y) ← (y, −x)
                const double xb = y, yb = -x;
                x = xb;
                y = yb;
            }
            const double hd = std::asin(std::clamp(-y, -1.0, 1.0)) / kDeg;
            const double vd = std::atan2(x, -z) / kDeg;
            p.candela[static_cast<size_t>(j) * ng + i] = grid.sample(hd, vd);
        }
    }
}

}  // namespace rb::photometry_detail
