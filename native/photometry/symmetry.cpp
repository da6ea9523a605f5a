// Rebuilding the full C circle from the planes a file stores. EULUMDAT Isym 1-4 and the
// LM-63 Type C horizontal ranges 0, 0-90, 0-180 and 90-270 are the same five symmetries
// (FORMATS.md 1.3 and 2.2); both parsers fold through here.
#include <algorithm>
#include <cmath>
#include <utility>

#include "photometry/detail.h"

namespace rb::photometry_detail {

namespace {
constexpr double kAngleTol = 1e-6;  // degrees; file angles carry at most ~6 digits

bool same_angle(double a, double b) {
    const double d = std::fabs(wrap_360(a) - wrap_360(b));
    return std::min(d, 360.0 - d) < kAngleTol;
}

// The first stored plane (in file order) at angle src, or the last one when none is there,
// by binary search over the wrapped angles. An IES file may store 100 000 planes: a linear
// search per output plane made the expansion quadratic (80-115 s for a valid 1.5 MB file).
class PlaneIndex {
public:
    explicit PlaneIndex(const std::vector<double>& stored_c) {
        for (size_t k = 0; k < stored_c.size(); ++k) m_by_angle.emplace_back(wrap_360(stored_c[k]), k);
        std::sort(m_by_angle.begin(), m_by_angle.end());
    }
    size_t find(double src) const {
        const double w = wrap_360(src);
        size_t best = m_by_angle.empty() ? 0 : m_by_angle.size() - 1, found = best + 1;
        for (const double centre : {w, w + 360.0, w - 360.0}) {  // 359.9999999 and 0 are one angle
            auto it = std::lower_bound(m_by_angle.begin(), m_by_angle.end(), std::make_pair(centre - kAngleTol, size_t(0)));
            for (; it != m_by_angle.end() && it->first < centre + kAngleTol; ++it)
                if (same_angle(it->first, w)) found = std::min(found, it->second);
        }
        return found <= best ? found : best;
    }

private:
    std::vector<std::pair<double, size_t>> m_by_angle;
};
}  // namespace

double wrap_360(double c_deg) {
    double c = std::fmod(c_deg, 360.0);
    if (c < 0.0) c += 360.0;
    if (c >= 360.0) c -= 360.0;
    return c;
}

double fold_c(CSymmetry s, double c_deg) {
    const double c = wrap_360(c_deg);
    switch (s) {
    case CSymmetry::none: return c;
    case CSymmetry::rotational: return 0.0;
    case CSymmetry::mirror_c0_c180: return c <= 180.0 ? c : 360.0 - c;  // I(C) = I(360-C)
    case CSymmetry::mirror_c90_c270_front:  // I(C) = I(180-C), stored C270..C360..C90
        return (c > 90.0 && c < 270.0) ? wrap_360(180.0 - c) : c;
    case CSymmetry::mirror_c90_c270_back:  // I(C) = I(180-C), stored C90..C180..C270
        return (c < 90.0 || c > 270.0) ? wrap_360(180.0 - c) : c;
    case CSymmetry::quadrant: {
        const double h = c <= 180.0 ? c : 360.0 - c;
        return h <= 90.0 ? h : 180.0 - h;
    }
    }
    return c;
}

int first_outside_domain(CSymmetry s, const std::vector<double>& stored_c) {
    if (s == CSymmetry::rotational) return -1;
    for (size_t i = 0; i < stored_c.size(); ++i)
        if (!same_angle(fold_c(s, stored_c[i]), stored_c[i])) return static_cast<int>(i);
    return -1;
}

void expand_c_planes(CSymmetry s, const std::vector<double>& stored_c,
                     const std::vector<double>& stored, size_t n_gamma, Photometry& p) {
    p.c_deg.clear();
    p.candela.clear();
    if (s == CSymmetry::rotational || stored_c.size() == 1) {
        // One curve for every plane: a single plane at C0 (intensity ignores C then).
        p.c_deg.push_back(0.0);
        p.candela.assign(stored.begin(), stored.begin() + static_cast<long>(n_gamma));
        return;
    }
    // Candidate output planes: the images a, -a, 180-a, 180+a of every stored plane that
    // fold back onto it.
    std::vector<double> planes;
    for (const double a : stored_c)
        for (const double img : {a, -a, 180.0 - a, 180.0 + a})
            if (same_angle(fold_c(s, img), a)) planes.push_back(wrap_360(img));
    std::sort(planes.begin(), planes.end());
    std::vector<double> unique;
    for (const double c : planes)
        if (unique.empty() || !same_angle(c, unique.back())) unique.push_back(c);
    if (unique.size() > 1 && same_angle(unique.front(), unique.back())) unique.pop_back();

    p.c_deg = unique;
    p.candela.resize(unique.size() * n_gamma);
    const PlaneIndex index(stored_c);
    for (size_t j = 0; j < unique.size(); ++j) {
        const size_t k = index.find(fold_c(s, unique[j]));
        std::copy_n(stored.begin() + static_cast<long>(k * n_gamma), n_gamma,
                    p.candela.begin() + static_cast<long>(j * n_gamma));
    }
}

}  // namespace rb::photometry_detail
