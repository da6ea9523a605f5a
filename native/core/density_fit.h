// The texel density that fits a scene into an element budget (issue 10: real scenes with
// the paper's fixed tiles). One tile per triangle gives every triangle the same (s-1)(s-2)/2
// elements however small it is, so a 50 k-triangle scene at the paper's 32-texel tiles is
// 24 M elements (3.7 GB, hours on llvmpipe) while its surfaces need a fraction of that. The
// add-on's presets bake such a scene at the highest uniform density whose elements fit the
// preset's budget; scenes within it keep the paper's tiles.
#pragma once

#include <cstddef>

#include "core/scene.h"
#include "core/settings.h"

namespace rb {

// Elements of the scene's atlas under these settings: the memory estimate's count
// (elements_per_tile of each valid triangle's tile).
size_t count_elements(const Scene& scene, const Settings& settings);

struct DensityFit {
    double texels_per_metre = 0.0;  // 0: the settings' own layout fits (nothing to change)
    size_t elements = 0;            // at that density (or of the settings' own layout)
    size_t unfitted_elements = 0;   // of the settings' own layout
    bool at_floor = false;          // every tile at min_tile_size: no density is below the budget
};

// The largest texels_per_metre (to 1%) whose layout has at most max_elements, where the
// settings' own layout has more; meshes with their own tile_size or density keep them.
// Where even the smallest tiles exceed the budget, the density at which they are reached.
DensityFit fit_texel_density(const Scene& scene, const Settings& settings, size_t max_elements);

}  // namespace rb
