#include "core/result.h"

#include <cmath>

#include "core/errors.h"

namespace rb {
namespace {

glm::vec3 bilinear(const std::vector<float>& img, int s, glm::vec2 texel) {
    float x = texel.x - 0.5f, y = texel.y - 0.5f;
    int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
    float tx = x - float(i), ty = y - float(j);
    auto at = [&](int a, int b) {
        a = glm::clamp(a, 0, s - 1);
        b = glm::clamp(b, 0, s - 1);
        const float* p = &img[(static_cast<size_t>(b) * s + a) * 4];
        return glm::vec3(p[0], p[1], p[2]);
    };
    return glm::mix(glm::mix(at(i, j), at(i + 1, j), tx), glm::mix(at(i, j + 1), at(i + 1, j + 1), tx), ty);
}

// Barycentrics (u, v) onto the triangle: u, v >= 0, u + v <= 1. Outside it the tile's
// neighbours in the atlas hold other triangles' light (issue 14).
glm::vec2 clamp_to_triangle(glm::vec2 b) {
    b = glm::max(b, glm::vec2(0.0f));
    const float s = b.x + b.y;
    return s > 1.0f ? b / s : b;
}

}  // namespace

std::vector<glm::vec3> Result::sample(int mesh, const std::vector<int>& triangles,
                                      const std::vector<glm::vec2>& barycentrics, bool irradiance) const {
    if (mesh < 0 || mesh >= static_cast<int>(layout.tiles.size()))
        throw InputError("mesh_id " + std::to_string(mesh) + " is not a mesh of this result");
    if (triangles.size() != barycentrics.size())
        throw InputError("triangle_ids and barycentrics must have the same length");
    const auto& tiles = layout.tiles[mesh];
    std::vector<glm::vec3> out(triangles.size(), glm::vec3(0.0f));
    // Points grouped by page, so that each page image is made once per call and only one
    // is held at a time.
    std::vector<std::vector<size_t>> by_page(pages.size());
    for (size_t k = 0; k < triangles.size(); ++k) {
        int t = triangles[k];
        if (t < 0 || t >= static_cast<int>(tiles.size()))
            throw InputError("triangle_ids[" + std::to_string(k) + "] = " + std::to_string(t) + " is out of range");
        glm::vec2 b = barycentrics[k];
        if (!std::isfinite(b.x) || !std::isfinite(b.y))
            throw InputError("barycentrics[" + std::to_string(k) + "] is not finite");
        if (tiles[t].page >= 0) by_page[tiles[t].page].push_back(k);
    }
    for (size_t p = 0; p < pages.size(); ++p) {
        if (by_page[p].empty()) continue;
        const std::vector<float> img = page_image(int(p), irradiance);
        for (size_t k : by_page[p]) {
            const auto& tile = tiles[triangles[k]];
            glm::vec2 b = clamp_to_triangle(barycentrics[k]);
            glm::vec2 q = tile.q[0] * (1.0f - b.x - b.y) + tile.q[1] * b.x + tile.q[2] * b.y;
            out[k] = bilinear(img, pages[p].size, q);
        }
    }
    return out;
}

}  // namespace rb
