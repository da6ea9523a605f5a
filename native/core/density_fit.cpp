#include "core/density_fit.h"

#include <cmath>

#include "atlas/atlas_layout.h"
#include "core/memory_estimate.h"

namespace rb {

size_t count_elements(const Scene& scene, const Settings& settings) {
    const auto sizes = density_tile_sizes(scene, settings);
    size_t n = 0;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            const glm::uvec3 i = mesh.triangles[t];
            if (!triangle_is_valid(mesh.positions[i.x], mesh.positions[i.y], mesh.positions[i.z])) continue;
            n += elements_per_tile(sizes.empty() ? settings.tile_size : sizes[m][t]);
        }
    }
    return n;
}

DensityFit fit_texel_density(const Scene& scene, const Settings& settings, size_t max_elements) {
    DensityFit fit;
    fit.unfitted_elements = fit.elements = count_elements(scene, settings);
    if (fit.elements <= max_elements || settings.texels_per_metre > 0.0) return fit;
    auto at = [&](double density) {
        Settings s = settings;
        s.texels_per_metre = density;
        return count_elements(scene, s);
    };
    // Tiles grow with density (a power of two above longest edge x density + 3), so the
    // count is a non-decreasing step function: bisect in log density between a density
    // whose tiles are all at min_tile_size and one over the budget.
    double lo = 1e-6, hi = 1.0;
    const size_t floor = at(lo);
    if (floor > max_elements) {
        // Even the smallest tiles are over: the highest density that keeps them all smallest.
        fit.at_floor = true;
        max_elements = floor;
    }
    while (at(hi) <= max_elements && hi < 1e7) hi *= 2.0;
    while (hi / lo > 1.01) {
        const double mid = std::sqrt(lo * hi);
        (at(mid) <= max_elements ? lo : hi) = mid;
    }
    fit.texels_per_metre = lo;
    fit.elements = at(lo);
    return fit;
}

}  // namespace rb
