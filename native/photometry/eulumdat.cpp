// EULUMDAT (.ldt) reader. Line layout: FORMATS.md 1.2 (helios32 / AGi32 / DIAL descriptions
// of Stockmar's 1990 format); symmetry indices: FORMATS.md 1.3.
#include <cmath>
#include <string_view>

#include "core/errors.h"
#include "photometry/detail.h"

namespace rb {
namespace {

using photometry_detail::CSymmetry;

// Numbered access to the file's lines with errors that name file, line and expectation.
class LdtLines {
public:
    LdtLines(std::string_view text, std::string name)
        : m_lines(photometry_detail::split_lines(text)), m_name(std::move(name)) {}

    int count() const { return static_cast<int>(m_lines.size()); }
    [[noreturn]] void fail(int line, const std::string& what) const {
        throw PhotometryError(m_name, line, what);
    }
    std::string_view text(int line, const char* what) const {
        if (line < 1 || line > count())
            fail(line, std::string("file ends after line ") + std::to_string(count()) +
                           "; expected " + what);
        return photometry_detail::trim(m_lines[static_cast<size_t>(line - 1)]);
    }
    double number(int line, const char* what) const {
        const std::string_view t = text(line, what);
        double v = 0.0;
        if (!photometry_detail::parse_double(t, v))
            fail(line, std::string("expected ") + what + ", found '" +
                           photometry_detail::to_utf8(t.substr(0, 40)) + "'");
        return v;
    }
    int integer(int line, const char* what, int lo, int hi) const {
        const double v = number(line, what);
        if (v != std::floor(v) || v < lo || v > hi)
            fail(line, std::string("expected ") + what + " (an integer in " +
                           std::to_string(lo) + ".." + std::to_string(hi) + "), found " +
                           std::to_string(v));
        return static_cast<int>(v);
    }

private:
    std::vector<std::string_view> m_lines;
    std::string m_name;
};

struct LdtHeader {
    int isym = 0, mc = 0, ng = 0, lamp_sets = 0;
    double dc = 0.0, conversion = 1.0, lorl = 0.0;
    double lamps = 0.0, flux = 0.0;  // lamp set 1 (26a, 26c)
    int c_line = 0;                  // first line of the C-angle list (28)
};

LdtHeader read_header(const LdtLines& f) {
    LdtHeader h;
    f.integer(2, "the type indicator Ityp", 0, 3);
    h.isym = f.integer(3, "the symmetry indicator Isym", 0, 4);
    h.mc = f.integer(4, "the number of C-planes Mc", 1, 3600);
    h.dc = f.number(5, "the C-plane spacing Dc");
    h.ng = f.integer(6, "the number of intensities per C-plane Ng", 1, 1801);
    f.number(7, "the gamma spacing Dg");
    h.lorl = f.number(23, "the light output ratio LORL (%)");
    h.conversion = f.number(24, "the intensity conversion factor");
    if (!(h.conversion > 0.0)) f.fail(24, "expected a positive intensity conversion factor");
    h.lamp_sets = f.integer(26, "the number of lamp sets n", 1, 99);
    // Lamp sets are blocks of six lines (26a-26f), FORMATS.md 1.2 "Lamp sets".
    h.lamps = f.number(27, "the number of lamps of lamp set 1");
    h.flux = f.number(29, "the total luminous flux of lamp set 1 (lm)");
    if (h.lamps >= 0.0 && !(h.flux > 0.0))
        f.fail(29, "expected a positive luminous flux for lamp set 1 (relative photometry)");
    h.c_line = 26 + 6 * h.lamp_sets + 10 + 1;
    if (h.isym == 2 && h.mc % 2 != 0) f.fail(4, "expected an even Mc for Isym 2");
    if ((h.isym == 3 || h.isym == 4) && h.mc % 4 != 0)
        f.fail(4, "expected Mc divisible by 4 for Isym " + std::to_string(h.isym));
    return h;
}

// 0-based indices into the C-angle list of the planes the file stores (Mc1..Mc2).
std::vector<int> stored_plane_indices(const LdtHeader& h) {
    std::vector<int> idx;
    switch (h.isym) {
    case 0: for (int i = 0; i < h.mc; ++i) idx.push_back(i); break;
    case 1: idx.push_back(0); break;
    case 2: for (int i = 0; i <= h.mc / 2; ++i) idx.push_back(i); break;
    case 3:  // Mc1 = 3Mc/4+1 is C270; the block wraps past Mc: C270 → C0 → C90.
        for (int k = 0; k <= h.mc / 2; ++k) idx.push_back((3 * h.mc / 4 + k) % h.mc);
        break;
    default: for (int i = 0; i <= h.mc / 4; ++i) idx.push_back(i); break;
    }
    return idx;
}

CSymmetry symmetry_of(int isym) {
    constexpr CSymmetry table[] = {CSymmetry::none, CSymmetry::rotational,
                                   CSymmetry::mirror_c0_c180, CSymmetry::mirror_c90_c270_front,
                                   CSymmetry::quadrant};
    return table[isym];
}

std::vector<double> read_angles(const LdtLines& f, int first_line, int n, double lo, double hi,
                                const char* what) {
    std::vector<double> a(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        a[static_cast<size_t>(i)] = f.number(first_line + i, what);
        const double v = a[static_cast<size_t>(i)];
        if (v < lo || v > hi)
            f.fail(first_line + i, std::string("expected ") + what + " within [" +
                                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
        if (i > 0 && !(v > a[static_cast<size_t>(i - 1)]))
            f.fail(first_line + i, std::string("expected ") + what + " in ascending order");
    }
    return a;
}

void note_spacing_mismatch(const LdtHeader& h, const std::vector<double>& c, Photometry& p) {
    if (h.dc <= 0.0 || c.size() < 2) return;
    const double step = c[1] - c[0];
    if (std::fabs(step - h.dc) > 1e-3)
        p.warnings.push_back("line 5 gives Dc = " + std::to_string(h.dc) +
                             " but the C-angle list steps by " + std::to_string(step) +
                             "; the angle list is used (FORMATS.md 1.4)");
}

}  // namespace

Photometry parse_eulumdat(const std::string& text, const std::string& name) {
    const LdtLines f(text, name);
    const LdtHeader h = read_header(f);
    const std::vector<int> planes = stored_plane_indices(h);
    const int g_line = h.c_line + h.mc;
    const int i_line = g_line + h.ng;
    const long last = i_line + static_cast<long>(planes.size()) * h.ng - 1;
    if (last > f.count())
        f.fail(f.count() + 1, "file ends after line " + std::to_string(f.count()) +
                                  "; expected " + std::to_string(planes.size() * h.ng) +
                                  " intensities up to line " + std::to_string(last));

    Photometry p;
    p.source = name;
    p.format = "EULUMDAT";
    const auto c_list = read_angles(f, h.c_line, h.mc, 0.0, 360.0, "a C angle (degrees)");
    p.gamma_deg = read_angles(f, g_line, h.ng, 0.0, 180.0, "a gamma angle (degrees)");
    if (c_list.back() >= 360.0 && h.mc > 1)
        f.fail(g_line - 1, "expected C angles below 360 (C360 is C0)");

    // Absolute photometry when the lamp count is negative (photometric-viewer convention,
    // FORMATS.md 1.4); otherwise cd/klm scaled by lamp set 1's total flux (line 26c).
    const bool absolute = h.lamps < 0.0;
    const double scale = h.conversion * (absolute ? 1.0 : h.flux / 1000.0);
    std::vector<double> stored_c;
    std::vector<double> stored;
    for (size_t k = 0; k < planes.size(); ++k) {
        stored_c.push_back(c_list[static_cast<size_t>(planes[k])]);
        for (int i = 0; i < h.ng; ++i) {
            const int line = i_line + static_cast<int>(k) * h.ng + i;
            const double v = f.number(line, "an intensity (cd/klm)");
            if (v < 0.0) f.fail(line, "expected a non-negative intensity");
            stored.push_back(v * scale);
        }
    }
    const CSymmetry sym = symmetry_of(h.isym);
    const int bad = photometry_detail::first_outside_domain(sym, stored_c);
    if (bad >= 0)
        f.fail(h.c_line + planes[static_cast<size_t>(bad)],
               "expected a C angle inside the half/quadrant that Isym " +
                   std::to_string(h.isym) + " stores");
    photometry_detail::expand_c_planes(sym, stored_c, stored, static_cast<size_t>(h.ng), p);
    note_spacing_mismatch(h, c_list, p);
    p.declared_lumens = absolute ? -1.0 : h.flux;
    p.light_output_ratio = h.lorl > 0.0 ? h.lorl / 100.0 : -1.0;
    photometry_detail::finalize(p, i_line);
    return p;
}

Photometry load_eulumdat(const std::string& path) {
    return parse_eulumdat(photometry_detail::read_file(path), path);
}

}  // namespace rb
