// Receiver hierarchy (issue 10): the elements of each triangle grouped into 2^k x 2^k texel
// blocks of its tile (the tile's mip level k), one coarse receiver per occupied block.
// Light reflected from surfaces is smooth away from its shooter, so a reflected-light shot
// evaluates form factor and visibility once per coarse receiver and its fine elements take
// that value (gather.comp); receivers near the shooter, and all direct light, keep the
// paper's per-texel evaluation.
#pragma once

#include <functional>
#include <vector>

#include "atlas/elements.h"

namespace rb {

struct CoarseReceivers {
    // Same layout as the fine elements: pos = area-weighted centroid, area = summed area,
    // normal = normalised area-weighted normal, tri = the global triangle, rho = area-weighted
    // reflectance, texel = only the fine elements' k_calculation_bit.
    std::vector<GpuElem> elems;
    std::vector<int> of;  // per fine element: its coarse receiver
    std::vector<int> members;          // fine elements grouped by coarse receiver
    std::vector<glm::ivec2> ranges;    // per coarse receiver: first index into members, count
    // Per coarse receiver: no fine element of it lies farther from its centroid (the per-texel
    // cull, receiver_cull.comp BY_COARSE, passes over a whole block by its bounding sphere);
    // infinite where it has no one centroid (area 0).
    std::vector<float> radius;
};

// element(e): the fine element e, asked for in increasing e (the engine reads them back from
// the GPU a chunk at a time: its CPU copy is gone by then). levels[g]: the mip level of
// triangle g's blocks (atlas/receiver_levels.h).
using ElementAt = std::function<const GpuElem&(size_t)>;
CoarseReceivers build_coarse_receivers(const ElementSet& set, size_t elements, const std::vector<int>& levels,
                                       const ElementAt& element);

}  // namespace rb
