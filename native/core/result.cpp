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

// Where a seamless sample also reads the triangle across its nearest smooth edge.
struct EdgeRead {
    size_t point;   // index into the call's points
    int tri;        // the neighbour
    glm::vec2 bary; // the edge point on it
    float weight;   // of the neighbour's value: 1/2 on the edge, 0 a texel away
};

// The nearest smooth edge of triangle t within a texel of tile point q: the read it needs.
bool edge_read(const std::vector<glm::ivec3>& nb, const TriangleTile& tile, int t, glm::vec2 b, glm::vec2 q,
               size_t point, EdgeRead& out) {
    float best = 1.0f;
    bool found = false;
    for (int k = 0; k < 3; ++k) {
        const int across = nb[size_t(t)][k];
        if (across < 0) continue;
        const glm::vec2 a = tile.q[k], c = tile.q[(k + 1) % 3], e = c - a;
        const float len = glm::length(e);
        if (!(len > 0.0f)) continue;
        const float d = std::fabs(e.x * (q.y - a.y) - e.y * (q.x - a.x)) / len;  // texels to the edge
        if (d >= best) continue;
        // Position along the edge from corner k, from the barycentrics (corner weights).
        const float w[3] = {1.0f - b.x - b.y, b.x, b.y};
        const float along = w[k] + w[(k + 1) % 3];
        const float s = along > 0.0f ? w[(k + 1) % 3] / along : 0.5f;
        // On the neighbour the edge runs the other way: its corner j + 1 is our corner k.
        const int j = across % 3;
        float v[3] = {0.0f, 0.0f, 0.0f};
        v[j] = s;
        v[(j + 1) % 3] = 1.0f - s;
        out = {point, across / 3, glm::vec2(v[1], v[2]), 0.5f * (1.0f - d)};
        best = d;
        found = true;
    }
    return found;
}

}  // namespace

std::vector<glm::vec3> Result::sample(int mesh, const std::vector<int>& triangles,
                                      const std::vector<glm::vec2>& barycentrics, bool irradiance,
                                      bool seamless) const {
    if (mesh < 0 || mesh >= static_cast<int>(layout.tiles.size()))
        throw InputError("mesh_id " + std::to_string(mesh) + " is not a mesh of this result");
    if (triangles.size() != barycentrics.size())
        throw InputError("triangle_ids and barycentrics must have the same length");
    const auto& tiles = layout.tiles[mesh];
    std::vector<glm::vec3> out(triangles.size(), glm::vec3(0.0f));
    seamless = seamless && size_t(mesh) < smooth_edges.size() && smooth_edges[size_t(mesh)].size() == tiles.size();
    // Points grouped by page, so that each page image is made once per call and only one
    // is held at a time; the neighbours' reads of seamless points likewise, after.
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
    std::vector<EdgeRead> reads;
    for (size_t p = 0; p < pages.size(); ++p) {
        if (by_page[p].empty()) continue;
        const std::vector<float> img = page_image(int(p), irradiance);
        for (size_t k : by_page[p]) {
            const auto& tile = tiles[triangles[k]];
            glm::vec2 b = clamp_to_triangle(barycentrics[k]);
            glm::vec2 q = tile.q[0] * (1.0f - b.x - b.y) + tile.q[1] * b.x + tile.q[2] * b.y;
            out[k] = bilinear(img, pages[p].size, q);
            EdgeRead r;
            if (seamless && edge_read(smooth_edges[size_t(mesh)], tile, triangles[k], b, q, k, r)) reads.push_back(r);
        }
    }
    if (reads.empty()) return out;
    std::vector<std::vector<size_t>> reads_by_page(pages.size());
    for (size_t i = 0; i < reads.size(); ++i) reads_by_page[size_t(tiles[size_t(reads[i].tri)].page)].push_back(i);
    std::vector<glm::vec3> blended = out;
    for (size_t p = 0; p < pages.size(); ++p) {
        if (reads_by_page[p].empty()) continue;
        const std::vector<float> img = page_image(int(p), irradiance);
        for (size_t i : reads_by_page[p]) {
            const EdgeRead& r = reads[i];
            const auto& tile = tiles[size_t(r.tri)];
            const glm::vec2 q = tile.q[0] * (1.0f - r.bary.x - r.bary.y) + tile.q[1] * r.bary.x + tile.q[2] * r.bary.y;
            blended[r.point] = glm::mix(out[r.point], bilinear(img, pages[p].size, q), r.weight);
        }
    }
    return blended;
}

}  // namespace rb
