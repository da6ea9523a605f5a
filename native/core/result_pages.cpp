// Page images made from the per-element answer, on the CPU and one page at a time, so that
// only the page being written or sampled is ever held (issue 10: memory). The same steps
// the GPU post pass used to run: scatter (alpha 1 = occupied), then dilation passes where
// an empty texel of a tile takes the mean of its filled neighbours of the same tile, so
// GL_LINEAR display sampling never blends in black (paper 3.1). Display only: the solve
// never reads these texels.
#include "core/result.h"

#include <string>

#include "atlas/elements.h"
#include "core/errors.h"

namespace rb {
namespace {

// Per texel of the page: the mesh triangle whose tile holds it, -1 outside every tile.
std::vector<int> tile_owner(const Result& r, int page) {
    const ResultPage& pg = r.pages[page];
    std::vector<int> owner(size_t(pg.size) * pg.size, -1);
    const auto& tiles = r.layout.tiles[pg.mesh];
    for (size_t t = 0; t < tiles.size(); ++t) {
        const TriangleTile& tile = tiles[t];
        if (tile.page != page) continue;
        for (int y = tile.y0; y < tile.y0 + tile.size; ++y)
            for (int x = tile.x0; x < tile.x0 + tile.size; ++x) owner[size_t(y) * pg.size + x] = int(t);
    }
    return owner;
}

void dilate(std::vector<float>& src, std::vector<float>& dst, const std::vector<int>& owner, int s) {
    for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
            const size_t i = size_t(y) * s + x;
            const float* c = &src[i * 4];
            float* out = &dst[i * 4];
            if (c[3] > 0.0f || owner[i] < 0) {
                for (int k = 0; k < 4; ++k) out[k] = c[k];
                continue;
            }
            float sum[3] = {0.0f, 0.0f, 0.0f}, n = 0.0f;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int qx = x + dx, qy = y + dy;
                    if (qx < 0 || qy < 0 || qx >= s || qy >= s) continue;
                    const size_t j = size_t(qy) * s + qx;
                    if (owner[j] != owner[i] || src[j * 4 + 3] <= 0.0f) continue;
                    for (int k = 0; k < 3; ++k) sum[k] += src[j * 4 + k];
                    n += 1.0f;
                }
            for (int k = 0; k < 3; ++k) out[k] = n > 0.0f ? sum[k] / n : 0.0f;
            out[3] = n > 0.0f ? 1.0f : 0.0f;
        }
}

}  // namespace

std::vector<float> Result::page_image(int page, bool irr) const {
    if (page < 0 || page >= int(pages.size()))
        throw InputError("page " + std::to_string(page) + " is not a page of this result (it has " +
                         std::to_string(pages.size()) + ")");
    const ResultPage& pg = pages[page];
    const int s = pg.size;
    std::vector<float> img(size_t(s) * s * 4, 0.0f);
    const auto& values = irr ? irradiance : radiosity;
    for (size_t e = pg.first; e < pg.first + pg.count; ++e) {
        const size_t x = texels[e] & k_texel_x_mask, y = texels[e] >> 16;
        float* p = &img[(y * size_t(s) + x) * 4];
        p[0] = values[e].r;
        p[1] = values[e].g;
        p[2] = values[e].b;
        p[3] = 1.0f;
    }
    if (dilation_passes > 0) {
        const std::vector<int> owner = tile_owner(*this, page);
        std::vector<float> tmp(img.size());
        for (int i = 0; i < dilation_passes; ++i) {
            dilate(img, tmp, owner, s);
            img.swap(tmp);
        }
    }
    return img;
}

}  // namespace rb
