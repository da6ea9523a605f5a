#include "core/region_error.h"

#include <algorithm>
#include <cmath>

namespace rb {

std::vector<RegionError> region_errors(const std::vector<RegionSums>& sums, const std::vector<int>& first,
                                       const std::vector<glm::ivec2>& sight, int rays, double ambient) {
    std::vector<RegionError> out(sums.size());
    if (rays <= 0 || first.size() != sums.size() + 1) return out;
    for (size_t c = 0; c < sums.size(); ++c) {
        const RegionSums& s = sums[c];
        RegionError& r = out[c];
        r.area = s.lit_area;
        r.centre = s.area > 0.0 ? s.centre_area / s.area : glm::dvec3(0.0);
        if (!(s.lit_area > 0.0)) continue;
        double missing = 0.0, reached = 0.0, rho_reached = 0.0;
        for (int i = first[c]; i < first[c + 1]; ++i) {
            const RegionSums& k = sums[size_t(sight[size_t(i)].x)];
            const double h = double(sight[size_t(i)].y);
            if (!(k.area > 0.0)) continue;
            missing += h * k.unshot / k.area;
            reached += h;
            rho_reached += h * k.rho_area / k.area;
        }
        const double c_share = reached / double(rays);
        const double rho_near = reached > 0.0 ? rho_reached / reached : 0.0;
        const double e_missing = (missing / double(rays)) / std::max(1e-6, 1.0 - rho_near * c_share);
        const double e_truth = s.shown / s.lit_area + e_missing;
        r.error = e_truth > 0.0 ? std::min(1.0, std::fabs(e_missing - ambient) / e_truth) : 0.0;
    }
    return out;
}

double worst_region_error(std::vector<RegionError> regions, double share) {
    double total = 0.0;
    for (const auto& r : regions) total += r.area;
    if (!(total > 0.0)) return 0.0;
    std::sort(regions.begin(), regions.end(), [](const RegionError& a, const RegionError& b) { return a.error > b.error; });
    double held = 0.0;
    for (const auto& r : regions) {
        held += r.area;
        if (held >= share * total) return r.error;
    }
    return 0.0;
}

}  // namespace rb
