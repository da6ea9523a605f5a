// Synthetic EULUMDAT / IES fixtures with analytic distributions, written by the test itself
// so that it runs anywhere (DESIGN.md "Photometric test files"): intensity() within 0.5%
// at random directions and integrated flux against the analytic flux.

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace rb_test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
using Distribution = std::function<double(double c_deg, double gamma_deg)>;  // cd

// EULUMDAT with Mc C-planes (uniform), Ng γ angles over [0, gamma_end], lamp set 1 with
// `flux` lm, so that the stored cd/klm values reproduce f in candela.
inline std::string ldt_text(int isym, int mc, int ng, double gamma_end, const Distribution& f,
                            double flux = 2000.0, double conversion = 1.0, int lamp_sets = 1,
                            const char* eol = "\r\n") {
    std::ostringstream o;
    o.precision(12);
    auto line = [&](const auto& v) { o << v << eol; };
    line("RadBake synthetic");
    line(1);
    line(isym);
    line(mc);
    line(360.0 / mc);
    line(ng);
    line(gamma_end / (ng - 1));
    for (int i = 8; i <= 12; ++i) line("");  // empty text lines are legal (FORMATS.md 1.1)
    for (int i = 13; i <= 21; ++i) line(0);
    line(100);  // DFF
    line(100);  // LORL
    line(conversion);
    line(0);
    line(lamp_sets);
    for (int s = 0; s < lamp_sets; ++s) {
        line(1);
        line("LED");
        line(s == 0 ? flux : 12345.0);  // later sets must not be summed
        line("3000K");
        line("1B");
        line(10);
    }
    for (int i = 0; i < 10; ++i) line(0.5);
    for (int j = 0; j < mc; ++j) line(j * 360.0 / mc);
    for (int i = 0; i < ng; ++i) line(i * gamma_end / (ng - 1));
    std::vector<int> planes;  // stored order, FORMATS.md 1.3 (Isym 3 from C270 through C0)
    if (isym == 0) for (int j = 0; j < mc; ++j) planes.push_back(j);
    if (isym == 1) planes.push_back(0);
    if (isym == 2) for (int j = 0; j <= mc / 2; ++j) planes.push_back(j);
    if (isym == 3) {
        for (int j = 3 * mc / 4; j < mc; ++j) planes.push_back(j);
        for (int j = 0; j <= mc / 4; ++j) planes.push_back(j);
    }
    if (isym == 4) for (int j = 0; j <= mc / 4; ++j) planes.push_back(j);
    for (const int j : planes)
        for (int i = 0; i < ng; ++i)
            line(f(j * 360.0 / mc, i * gamma_end / (ng - 1)) * 1000.0 / flux / conversion);
    return o.str();
}

// IES LM-63-2002 absolute file; `h` horizontal and `v` vertical angles, type 1 (C), 2 (B),
// 3 (A); f is evaluated at (h, v) as the file's own angles.
inline std::string ies_text(int type, const std::vector<double>& h, const std::vector<double>& v,
                            const Distribution& f, double multiplier = 1.0,
                            const std::string& tilt = "NONE") {
    std::ostringstream o;
    o.precision(12);
    o << "IESNA:LM-63-2002\n[TEST] synthetic\n[MANUFAC] RadBake tests\n";
    o << "[OTHER] first line\n[MORE] second line\nTILT=" << tilt << "\n";
    if (tilt == "INCLUDE") o << "1\n3\n0 45 90\n1 0.9 0.8\n";
    o << "1 -1 " << multiplier << " " << v.size() << " " << h.size() << " " << type
      << " 2 0 0 0\n1 1 10\n";
    for (size_t i = 0; i < v.size(); ++i) o << v[i] << (i + 1 < v.size() ? " " : "\n");
    for (size_t i = 0; i < h.size(); ++i) o << h[i] << (i + 1 < h.size() ? " " : "\n");
    for (const double hh : h) {
        for (size_t i = 0; i < v.size(); ++i) o << f(hh, v[i]) / multiplier << " ";
        o << "\n";
    }
    return o.str();
}

inline std::vector<double> range(double first, double last, double step) {
    std::vector<double> a;
    const int n = static_cast<int>(std::lround((last - first) / step));
    for (int i = 0; i <= n; ++i) a.push_back(first + i * step);
    return a;
}

}  // namespace rb_test

#include <gtest/gtest.h>

#include <random>

#include "core/errors.h"
#include "photometry/photometry.h"

namespace {

using namespace rb_test;

constexpr double kI0 = 1000.0;  // cd

double cosg(double g) { return std::max(0.0, std::cos(g * kDeg)); }

// |I - f| <= 0.5% of f where f carries at least 10% of the peak, and <= 0.05% of the peak
// elsewhere (relative error of a bilinear table is unbounded where f -> 0 at the horizon).
void expect_matches(const rb::Photometry& p, const Distribution& f, double peak,
                    const char* label, unsigned seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int checked = 0;
    for (int k = 0; k < 2000; ++k) {
        const double c = 360.0 * u(rng);
        const double g = std::acos(1.0 - 2.0 * u(rng)) / kDeg;  // uniform on the sphere
        const double want = f(c, g), got = p.intensity(c, g);
        if (want >= 0.1 * peak) {
            ASSERT_NEAR(got, want, 0.005 * want) << label << " C=" << c << " g=" << g;
            ++checked;
        } else {
            ASSERT_NEAR(got, want, 5e-4 * peak) << label << " C=" << c << " g=" << g;
        }
    }
    EXPECT_GT(checked, 300) << label;
}

struct LdtCase {
    int isym;
    int mc;
    const char* label;
    Distribution f;
    double flux;  // analytic ∫ f dΩ
};

std::vector<LdtCase> ldt_cases() {
    return {
        {0, 72, "Isym0 (1+0.3cosC+0.2sinC)cos g",
         [](double c, double g) {
             return kI0 * (1 + 0.3 * std::cos(c * kDeg) + 0.2 * std::sin(c * kDeg)) * cosg(g);
         },
         kPi * kI0},
        {1, 1, "Isym1 cos^3 g", [](double, double g) { return kI0 * std::pow(cosg(g), 3); },
         2 * kPi * kI0 / 4},
        {2, 72, "Isym2 (1+0.5cosC)cos g",
         [](double c, double g) { return kI0 * (1 + 0.5 * std::cos(c * kDeg)) * cosg(g); },
         kPi * kI0},
        // I(C) = I(180-C); the stored block starts at C270 where sin C = -1, so a reader that
        // took the block as C90..C270 would swap the bright and the dim side.
        {3, 72, "Isym3 (1+0.5sinC)cos g",
         [](double c, double g) { return kI0 * (1 + 0.5 * std::sin(c * kDeg)) * cosg(g); },
         kPi * kI0},
        {4, 144, "Isym4 (1+0.5cos2C)cos g",
         [](double c, double g) { return kI0 * (1 + 0.5 * std::cos(2 * c * kDeg)) * cosg(g); },
         kPi * kI0},
    };
}

TEST(PhotometrySynthetic, EulumdatEverySymmetry) {
    for (const auto& tc : ldt_cases()) {
        const auto p = rb::parse_eulumdat(ldt_text(tc.isym, tc.mc, 91, 90.0, tc.f), tc.label);
        EXPECT_EQ(p.ldt.gamma_max, 90.0) << tc.label;
        EXPECT_EQ(p.declared_lumens, 2000.0) << tc.label;
        ASSERT_FALSE(p.c_deg.empty());
        EXPECT_EQ(p.c_deg.front(), 0.0);
        EXPECT_LT(p.c_deg.back(), 360.0);
        expect_matches(p, tc.f, 1.5 * kI0, tc.label);
        EXPECT_NEAR(p.integrated_lumens(), tc.flux, 0.003 * tc.flux) << tc.label;
    }
}

TEST(PhotometrySynthetic, EulumdatIsym3OrientationAtKnownPlanes) {
    const auto cases = ldt_cases();
    const auto& tc = cases[3];
    const auto p = rb::parse_eulumdat(ldt_text(3, 72, 91, 90.0, tc.f), "isym3");
    EXPECT_NEAR(p.intensity(90.0, 0.0), 1.5 * kI0, 1e-3);   // C90 bright (sin = +1)
    EXPECT_NEAR(p.intensity(270.0, 0.0), 0.5 * kI0, 1e-3);  // C270 dim
}

TEST(PhotometrySynthetic, EulumdatFullSphereUsesGammaMax180) {
    const Distribution f = [](double, double g) { return kI0 * (0.6 + 0.4 * std::cos(g * kDeg)); };
    const auto p = rb::parse_eulumdat(ldt_text(1, 1, 181, 180.0, f, 2000.0, 1.0, 1, "\n"), "up");
    EXPECT_EQ(p.ldt.gamma_max, 180.0);
    expect_matches(p, f, kI0, "full sphere");
    EXPECT_NEAR(p.integrated_lumens(), 2.4 * kPi * kI0, 1e-3 * 2.4 * kPi * kI0);
}

TEST(PhotometrySynthetic, EulumdatScalingUsesConversionAndFirstLampSetOnly) {
    const auto cases = ldt_cases();
    const auto& tc = cases[2];
    const auto p = rb::parse_eulumdat(ldt_text(2, 72, 91, 90.0, tc.f, 4000.0, 2.5, 3), "sets");
    EXPECT_EQ(p.declared_lumens, 4000.0);
    expect_matches(p, tc.f, 1.5 * kI0, "3 lamp sets, conversion 2.5");
}

TEST(PhotometrySynthetic, EulumdatNegativeLampCountIsAbsolute) {
    std::string text = ldt_text(1, 1, 91, 90.0, ldt_cases()[1].f, 1000.0);
    // Line 27 (lamp count of set 1) "1" -> "-1": the table is then read as candela as is.
    size_t pos = 0;
    for (int line = 1; line < 27; ++line) pos = text.find("\r\n", pos) + 2;
    text.replace(pos, 1, "-1");
    const auto p = rb::parse_eulumdat(text, "abs");
    EXPECT_LT(p.declared_lumens, 0.0);
    EXPECT_NEAR(p.max_candela, kI0, 1e-9);
}

struct IesCase {
    std::vector<double> h;
    const char* label;
    Distribution f;  // in C-γ
};

TEST(PhotometrySynthetic, IesTypeCEveryHorizontalRange) {
    const auto c_of = [](double k) { return k * kDeg; };
    const std::vector<IesCase> cases = {
        {{0.0}, "H 0", [](double, double g) { return kI0 * std::pow(cosg(g), 3); }},
        {range(0, 90, 2.5), "H 0-90",
         [&](double c, double g) { return kI0 * (1 + 0.5 * std::cos(2 * c_of(c))) * cosg(g); }},
        {range(0, 180, 5), "H 0-180",
         [&](double c, double g) { return kI0 * (1 + 0.5 * std::cos(c_of(c))) * cosg(g); }},
        {range(0, 360, 5), "H 0-360",
         [&](double c, double g) {
             return kI0 * (1 + 0.3 * std::cos(c_of(c)) + 0.2 * std::sin(c_of(c))) * cosg(g);
         }},
        {range(90, 270, 5), "H 90-270",
         [&](double c, double g) { return kI0 * (1 + 0.5 * std::sin(c_of(c))) * cosg(g); }},
    };
    for (const auto& tc : cases) {
        const std::string text = ies_text(1, tc.h, range(0, 90, 1), tc.f, 2.0, "INCLUDE");
        const auto p = rb::parse_ies(text, tc.label, ".");
        EXPECT_EQ(p.format, "IES LM-63-2002");
        expect_matches(p, tc.f, 1.5 * kI0, tc.label);
        const double flux = tc.h.size() == 1 ? kPi * kI0 / 2 : kPi * kI0;
        EXPECT_NEAR(p.integrated_lumens(), flux, 0.003 * flux) << tc.label;
    }
}

TEST(PhotometrySynthetic, IesKeywordsAndMore) {
    const auto p = rb::parse_ies(ies_text(1, {0.0}, range(0, 90, 5), ldt_cases()[1].f), "k", ".");
    ASSERT_GE(p.keywords.size(), 3u);
    EXPECT_EQ(p.keywords[2].first, "OTHER");
    EXPECT_EQ(p.keywords[2].second, "first line\nsecond line");
}

// Type B: H in the plane, V about the horizontal polar axis, beam (0,0) at nadir
// (ies_types.cpp). cosH·cosV is then exactly cos γ, and cosH·sinV = sinγ·cosC, so an
// asymmetric term checks that the conversion rotates directions instead of relabelling.
TEST(PhotometrySynthetic, IesTypeBConvertedByRotation) {
    const Distribution fb = [](double h, double v) {
        return kI0 * std::cos(h * kDeg) * std::cos(v * kDeg) *
               (1 + 0.5 * std::cos(h * kDeg) * std::sin(v * kDeg));
    };
    const Distribution fc = [](double c, double g) {
        return kI0 * cosg(g) * (1 + 0.5 * std::sin(g * kDeg) * std::cos(c * kDeg));
    };
    for (const double h0 : {-90.0, 0.0}) {  // full and mirrored (0..90) horizontal range
        const auto text = ies_text(2, range(h0, 90, 1), range(-90, 90, 1), fb);
        const auto p = rb::parse_ies(text, "typeB", ".");
        EXPECT_EQ(p.ldt.gamma_max, 90.0);
        expect_matches(p, fc, 1.5 * kI0, "type B");
        EXPECT_NEAR(p.integrated_lumens(), kPi * kI0, 0.003 * kPi * kI0);
    }
}

TEST(PhotometrySynthetic, IesTypeAIsTypeBRotatedAboutVertical) {
    const Distribution fa = [](double h, double v) {
        return kI0 * std::cos(h * kDeg) * std::cos(v * kDeg) *
               (1 + 0.5 * std::cos(h * kDeg) * std::sin(v * kDeg));
    };
    const Distribution fc = [](double c, double g) {
        return kI0 * cosg(g) * (1 + 0.5 * std::sin(g * kDeg) * std::sin(c * kDeg));
    };
    const auto p = rb::parse_ies(ies_text(3, range(-90, 90, 1), range(-90, 90, 1), fa), "A", ".");
    expect_matches(p, fc, 1.5 * kI0, "type A");
}

// The lookup must be GL_LINEAR on the texture: exact at texel centres, linear between them.
TEST(PhotometrySynthetic, IntensityIsBilinearOnTexels) {
    const auto cases = ldt_cases();
    const auto& tc = cases[0];
    const auto p = rb::parse_eulumdat(ldt_text(0, 72, 91, 90.0, tc.f), "grid");
    const auto& t = p.ldt;
    auto texel = [&](int j, int i) { return t.values[static_cast<size_t>(j * t.width + i)] * t.imax; };
    const double dg = t.gamma_max / (t.width - 1), dc = 360.0 / t.height;
    EXPECT_NEAR(p.intensity(3 * dc, 10 * dg), texel(3, 10), 1e-9);
    EXPECT_NEAR(p.intensity(3.5 * dc, 10.25 * dg),
                0.5 * (0.75 * texel(3, 10) + 0.25 * texel(3, 11)) +
                    0.5 * (0.75 * texel(4, 10) + 0.25 * texel(4, 11)),
                1e-9);
    // Repeat across 360: between the last plane and C0.
    EXPECT_NEAR(p.intensity(360.0 - 0.5 * dc, 20 * dg),
                0.5 * (texel(t.height - 1, 20) + texel(0, 20)), 1e-9);
    EXPECT_EQ(p.intensity(0.0, 90.5), 0.0);  // above gamma_max
}

TEST(PhotometrySynthetic, IntegratedLumensMatchesBruteForceQuadrature) {
    const auto cases = ldt_cases();
    const auto& tc = cases[3];
    const auto p = rb::parse_eulumdat(ldt_text(3, 72, 91, 90.0, tc.f), "quad");
    const int n = 720;
    double sum = 0.0;
    for (int j = 0; j < 2 * n; ++j)
        for (int i = 0; i < n; ++i) {
            const double c = (j + 0.5) * 180.0 / n, g = (i + 0.5) * 180.0 / n;
            sum += p.intensity(c, g) * std::sin(g * kDeg);
        }
    sum *= (kPi / n) * (kPi / n);
    EXPECT_NEAR(p.integrated_lumens(), sum, 1e-3 * sum);
}

}  // namespace
