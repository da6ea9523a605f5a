#include "atlas/coarse_receivers.h"

#include <algorithm>
#include <limits>

namespace rb {

CoarseReceivers build_coarse_receivers(const ElementSet& set, size_t elements, const std::vector<int>& levels,
                                       const ElementAt& element) {
    CoarseReceivers out;
    out.of.assign(elements, 0);
    // At most one coarse receiver per block and per element: reserved, so that growth by
    // doubling never holds two copies of the array (issue 10: memory).
    size_t bound = 0;
    for (size_t g = 0; g < set.tris.size(); ++g) {
        const size_t per_row = size_t(std::max(set.tris[g].info.w >> levels[g], 1));
        bound += std::min(per_row * per_row, size_t(set.tris[g].info.y));
    }
    out.elems.reserve(bound);
    std::vector<int> count;  // fine elements per coarse receiver
    count.reserve(bound);
    std::vector<glm::vec3> normal_sum;  // area-weighted, per coarse receiver
    normal_sum.reserve(bound);
    std::vector<glm::vec3> lo, hi;  // bounds of the fine elements' positions, per coarse receiver
    lo.reserve(bound);
    hi.reserve(bound);
    std::vector<int> slot;   // block of the current tile -> coarse index, -1 if none yet
    for (size_t g = 0; g < set.tris.size(); ++g) {
        const GpuTri& t = set.tris[g];
        const int level = levels[g];
        const int per_row = std::max(t.info.w >> level, 1);
        slot.assign(size_t(per_row) * per_row, -1);
        for (int i = 0; i < t.info.y; ++i) {
            const size_t e = size_t(t.info.x + i);
            const GpuElem& el = element(e);
            const glm::ivec2 b = glm::clamp((el.texel_xy() - glm::ivec2(t.tile)) >> level, glm::ivec2(0),
                                            glm::ivec2(per_row - 1));
            int& c = slot[size_t(b.y) * per_row + b.x];
            if (c < 0) {
                c = int(out.elems.size());
                out.elems.push_back({glm::vec3(0.0f), 0.0f, 0u, uint32_t(g), glm::vec3(0.0f), el.texel & k_calculation_bit});
                count.push_back(0);
                normal_sum.emplace_back(0.0f);
                lo.push_back(el.pos);
                hi.push_back(el.pos);
            }
            GpuElem& ce = out.elems[size_t(c)];
            const float a = el.area;
            ce.pos += el.pos * a;
            ce.area += a;
            normal_sum[size_t(c)] += el.unit_normal() * a;
            ce.rho += el.rho * a;
            ++count[size_t(c)];
            lo[size_t(c)] = glm::min(lo[size_t(c)], el.pos);
            hi[size_t(c)] = glm::max(hi[size_t(c)], el.pos);
            out.of[e] = c;
        }
    }
    out.ranges.assign(out.elems.size(), glm::ivec2(0));
    out.radius.assign(out.elems.size(), 0.0f);
    for (size_t c = 0, first = 0; c < out.elems.size(); ++c) {
        out.ranges[c] = glm::ivec2(int(first), count[c]);
        first += size_t(count[c]);
    }
    out.members.assign(elements, 0);
    {
        std::vector<int> fill(out.elems.size(), 0);
        for (size_t e = 0; e < out.of.size(); ++e) {
            const int c = out.of[e];
            out.members[size_t(out.ranges[c].x + fill[c]++)] = int(e);
        }
    }
    for (size_t c = 0; c < out.elems.size(); ++c) {
        GpuElem& ce = out.elems[c];
        const float a = ce.area;
        if (a > 0.0f) {
            ce.pos /= a;
            ce.rho /= a;
        }
        const float len = glm::length(normal_sum[c]);
        // A block whose normals cancel (smooth normals folding within two texels) has no
        // one normal: area 0 tells gather.comp to evaluate its elements one by one.
        ce.normal = encode_normal(len > 0.0f ? normal_sum[c] / len : glm::vec3(0.0f));
        if (!(len > 0.0f)) ce.area = 0.0f;
        // The farthest corner of the elements' bounds from the centroid, rounded up: every
        // element lies within it.
        const glm::vec3 reach = glm::max(hi[c] - ce.pos, ce.pos - lo[c]);
        out.radius[c] = ce.area > 0.0f ? glm::length(reach) * (1.0f + 1e-5f) + 1e-7f * glm::length(ce.pos)
                                       : std::numeric_limits<float>::infinity();
    }
    return out;
}

}  // namespace rb
