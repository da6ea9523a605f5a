// Paper 3 preprocessing: every triangle rasterised into its tile as polygon plus 1-pixel
// outline (paper 3.1), giving per texel the global triangle it belongs to (-1: none).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"

namespace rb::gpu {

// corners: 3 per global triangle (page texel x, y, global index, page); triangles of page p
// are the range [pages[p].tri_begin, tri_end). Returns one int image per page (row 0 = v 0).
std::vector<std::vector<int>> rasterize_occupancy(const AtlasLayout& layout,
                                                    const std::vector<glm::vec4>& corners);

}  // namespace rb::gpu
