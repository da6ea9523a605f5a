// Light distribution texture (paper 3.2) and the lookups that mirror GPU sampling.
//
// Full-sphere extension. The paper's LDT covers one half space (n'g × mc, eq. 13 maps the
// elevation of the lower half space onto [0,1]). Uplights, wall washers and pendants with an
// up-light component emit into both half spaces, so the texture's γ axis spans
// [0, gamma_max] with gamma_max = 90 when the file's distribution has no flux above the
// horizon (the paper's texture, at the resolution of the file) and gamma_max = 180 otherwise
// (the same rows extended over the zenith). "No flux above the horizon" is decided on the
// piecewise-linear reading of the file (raw_intensity): every sample above 90° is zero and
// the interpolated value at 90° is zero, so nothing is dropped. The GPU samples with
//   u = (0.5 + γ/gamma_max·(width-1)) / width,   v = (0.5 + C/360·height) / height
// (GL_LINEAR, clamp in u, repeat in v) and returns 0 for γ > gamma_max.
#include <algorithm>
#include <cmath>
#include <limits>

#include "photometry/detail.h"

namespace rb {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxGammaDivisions = 720;  // γ step >= 0.25° (0.125° for a half space)
constexpr int kMaxCDivisions = 1440;     // C step >= 0.25°

// Smallest k <= max_div such that every angle in [0, range] is a multiple of range/k.
int grid_divisions(const std::vector<double>& angles, double range, int max_div) {
    for (int k = 1; k <= max_div; ++k) {
        const double step = range / k;
        bool all = true;
        for (const double a : angles) {
            if (a > range + 1e-9) continue;
            const double q = a / step;
            if (std::fabs(q - std::round(q)) * step > 1e-4) { all = false; break; }
        }
        if (all) return k;
    }
    return max_div;
}

// Linear interpolation weights in an ascending list; false when x is outside [front, back].
bool bracket(const std::vector<double>& a, double x, size_t& i0, size_t& i1, double& t) {
    if (a.empty() || x < a.front() || x > a.back()) return false;
    if (a.size() == 1) { i0 = i1 = 0; t = 0.0; return true; }
    const auto it = std::upper_bound(a.begin(), a.end(), x);
    i1 = it == a.end() ? a.size() - 1 : static_cast<size_t>(it - a.begin());
    i0 = i1 - 1;
    t = (x - a[i0]) / (a[i1] - a[i0]);
    return true;
}

// Periodic bracket over C planes in [0,360): wraps from the last plane to the first + 360.
void bracket_c(const std::vector<double>& c, double x, size_t& j0, size_t& j1, double& t) {
    const size_t n = c.size();
    if (n == 1) { j0 = j1 = 0; t = 0.0; return; }
    if (x >= c.front() && x <= c.back()) {
        bracket(c, x, j0, j1, t);
        return;
    }
    j0 = n - 1;
    j1 = 0;
    const double span = c.front() + 360.0 - c.back();
    const double dx = x >= c.back() ? x - c.back() : x + 360.0 - c.back();
    t = span > 0.0 ? dx / span : 0.0;
}

bool upper_half_dark(const Photometry& p) {
    const auto& g = p.gamma_deg;
    if (g.empty() || g.back() <= 90.0) return true;
    // Rounding noise (e.g. cos 90° from a Type B conversion) is not flux: 1e-9 of the peak.
    double peak = 0.0;
    for (const double v : p.candela) peak = std::max(peak, v);
    const double zero = 1e-9 * peak;
    const size_t ng = g.size();
    for (size_t j = 0; j < p.c_deg.size(); ++j) {
        for (size_t i = 0; i < ng; ++i)
            if (g[i] > 90.0 && p.candela[j * ng + i] > zero) return false;
        if (p.raw_intensity(p.c_deg[j], 90.0) > zero) return false;
    }
    return true;
}

}  // namespace

double Photometry::raw_intensity(double c, double g) const {
    if (c_deg.empty() || gamma_deg.empty() || !std::isfinite(c)) return 0.0;
    size_t i0 = 0, i1 = 0, j0 = 0, j1 = 0;
    double tg = 0.0, tc = 0.0;
    if (!bracket(gamma_deg, g, i0, i1, tg)) return 0.0;
    bracket_c(c_deg, photometry_detail::wrap_360(c), j0, j1, tc);
    const size_t ng = gamma_deg.size();
    const double a = candela[j0 * ng + i0] * (1 - tg) + candela[j0 * ng + i1] * tg;
    const double b = candela[j1 * ng + i0] * (1 - tg) + candela[j1 * ng + i1] * tg;
    return a * (1 - tc) + b * tc;
}

LightDistributionTexture make_ldt(const Photometry& p, int gamma_samples, int c_samples) {
    LightDistributionTexture t;
    t.gamma_max = upper_half_dark(p) ? 90.0 : 180.0;
    t.width = gamma_samples > 1
                  ? gamma_samples
                  : grid_divisions(p.gamma_deg, t.gamma_max, kMaxGammaDivisions) + 1;
    t.height = c_samples > 0 ? c_samples : grid_divisions(p.c_deg, 360.0, kMaxCDivisions);
    t.imax = p.max_candela;
    if (!(t.imax > 0.0))
        for (const double v : p.candela) t.imax = std::max(t.imax, v);
    t.values.assign(static_cast<size_t>(t.width) * static_cast<size_t>(t.height), 0.0f);
    if (!(t.imax > 0.0)) return t;
    for (int j = 0; j < t.height; ++j) {
        const double c = j * 360.0 / t.height;
        for (int i = 0; i < t.width; ++i) {
            const double g = i * t.gamma_max / (t.width - 1);
            const double v = p.raw_intensity(c, g) / t.imax;
            t.values[static_cast<size_t>(j) * t.width + i] = static_cast<float>(v);
        }
    }
    return t;
}

double Photometry::intensity(double c, double g) const {
    const LightDistributionTexture& t = ldt;
    if (!std::isfinite(c) || !std::isfinite(g)) return std::numeric_limits<double>::quiet_NaN();
    if (t.values.empty() || t.width < 2 || t.height < 1) return raw_intensity(c, g);
    if (g > t.gamma_max) return 0.0;
    // GL_LINEAR: texel-space coordinate = u·width − 0.5 (the header's u formula), clamp.
    const double s = std::max(0.0, g / t.gamma_max * (t.width - 1));
    const int i0 = std::min(static_cast<int>(std::floor(s)), t.width - 1);
    const int i1 = std::min(i0 + 1, t.width - 1);
    const double fs = std::min(s - i0, 1.0);
    // Repeat along C: v·height − 0.5 = C/360·height.
    const double tc = photometry_detail::wrap_360(c) / 360.0 * t.height;
    const int j0 = static_cast<int>(std::floor(tc)) % t.height;
    const int j1 = (j0 + 1) % t.height;
    const double ft = tc - std::floor(tc);
    auto at = [&](int j, int i) { return static_cast<double>(t.values[j * t.width + i]); };
    const double a = at(j0, i0) * (1 - fs) + at(j0, i1) * fs;
    const double b = at(j1, i0) * (1 - fs) + at(j1, i1) * fs;
    return (a * (1 - ft) + b * ft) * t.imax;
}

// Exact integral of the bilinear lookup: along C the periodic piecewise-linear rows integrate
// to Δc·Σ_j (trapezoid rule is exact); along γ each cell is linear f and
// ∫_a^b f(γ) sinγ dγ = f_a (cos a − cos b) + (f_b − f_a)/h · (sin b − sin a − h cos b).
double Photometry::integrated_lumens() const {
    const LightDistributionTexture& t = ldt;
    if (t.values.empty() || t.width < 2 || t.height < 1) return 0.0;
    const double dc = 2.0 * kPi / t.height;
    std::vector<double> column(static_cast<size_t>(t.width), 0.0);
    for (int j = 0; j < t.height; ++j)
        for (int i = 0; i < t.width; ++i)
            column[static_cast<size_t>(i)] += t.values[static_cast<size_t>(j) * t.width + i];
    const double h = t.gamma_max / (t.width - 1) * kPi / 180.0;
    double sum = 0.0;
    for (int i = 0; i + 1 < t.width; ++i) {
        const double a = i * h, b = (i + 1) * h;
        const double fa = column[static_cast<size_t>(i)];
        const double fb = column[static_cast<size_t>(i) + 1];
        sum += fa * (std::cos(a) - std::cos(b)) +
               (fb - fa) / h * (std::sin(b) - std::sin(a) - h * std::cos(b));
    }
    return sum * dc * t.imax;
}

}  // namespace rb
