// The lightmap's texel size over a scene (issue 13: texel density is the user's control, and
// the report says what it gave): the world-space edge of one page texel per triangle.
#pragma once

#include <vector>

#include "atlas/elements.h"
#include "core/scene.h"

namespace rb {

struct TexelSizes {
    double min = 0.0, median = 0.0, max = 0.0;  // metres; 0 when no triangle counts
};

// sqrt of the world area one texel covers (|texel_x × texel_y|: a thin triangle's texels are
// long, its area per texel is what the density sets), over the triangles of meshes without a
// fixed tile_size (the add-on's sphere lamps: lightmaps nobody reads).
TexelSizes texel_sizes(const ElementSet& set, const Scene& scene);

}  // namespace rb
