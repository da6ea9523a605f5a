#include "atlas/tile_polygon.h"

#include <algorithm>
#include <cmath>

namespace rb {

namespace {

// Sutherland-Hodgman: the square clipped by the triangle's three edges into `out`, on the
// stack (each edge adds at most one vertex: at most 7); returns the vertex count. Texels
// wholly on the triangle's side of an edge skip its clipping (most of a tile's).
int clip_square(const TriangleTile& tile, glm::dvec2 origin, double size, glm::dvec2 (&out)[8]) {
    const glm::dvec2 q[3] = {glm::dvec2(tile.q[0]), glm::dvec2(tile.q[1]), glm::dvec2(tile.q[2])};
    const double orient = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
    glm::dvec2* a = out;
    glm::dvec2 b[8];
    a[0] = origin;
    a[1] = origin + glm::dvec2(size, 0);
    a[2] = origin + glm::dvec2(size, size);
    a[3] = origin + glm::dvec2(0, size);
    int n = 4;
    for (int k = 0; k < 3 && n > 0; ++k) {
        const glm::dvec2 e0 = q[k], e1 = q[(k + 1) % 3];
        double side[8];
        int inside = 0;
        for (int i = 0; i < n; ++i) {
            side[i] = ((e1.x - e0.x) * (a[i].y - e0.y) - (e1.y - e0.y) * (a[i].x - e0.x)) * orient;
            inside += side[i] >= 0;
        }
        if (inside == n) continue;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const int j = (i + 1) % n;
            if (side[i] >= 0) b[m++] = a[i];
            if ((side[i] >= 0) != (side[j] >= 0)) b[m++] = a[i] + (a[j] - a[i]) * (side[i] / (side[i] - side[j]));
        }
        n = m;
        std::copy(b, b + n, a);
    }
    return n;
}

double shoelace_area(const glm::dvec2* poly, size_t n) {
    double a2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
        const auto &p = poly[i], &r = poly[(i + 1) % n];
        a2 += p.x * r.y - p.y * r.x;
    }
    return 0.5 * std::fabs(a2);
}

}  // namespace

std::vector<glm::dvec2> square_in_triangle(const TriangleTile& tile, glm::dvec2 origin, double size) {
    glm::dvec2 poly[8];
    const int n = clip_square(tile, origin, size, poly);
    return std::vector<glm::dvec2>(poly, poly + n);
}

double square_coverage(const TriangleTile& tile, glm::dvec2 origin, double size) {
    glm::dvec2 poly[8];
    return shoelace_area(poly, size_t(clip_square(tile, origin, size, poly)));
}

double polygon_area(const std::vector<glm::dvec2>& poly) { return shoelace_area(poly.data(), poly.size()); }

std::vector<glm::dvec3> block_polygon(const TriangleTile& tile, const GpuTri& tri, glm::ivec2 texel, int level) {
    const glm::ivec2 tile0(tile.x0, tile.y0);
    const int size = std::min(1 << level, tile.size);
    const glm::ivec2 local = (texel - tile0) / size * size;
    const auto poly = square_in_triangle(tile, glm::dvec2(tile0 + local), double(size));
    // The tile map (set_tile_map): world = p0 + texel_x (q - q0).x + texel_y (q - q0).y.
    const glm::dvec3 p0(tri.p[0]), tx(tri.texel_x), ty(tri.texel_y);
    const glm::dvec2 q0(tile.q[0]);
    std::vector<glm::dvec3> out;
    for (const auto& q : poly) {
        glm::dvec2 d = q - q0;
        const glm::dvec3 w = p0 + tx * d.x + ty * d.y;
        // Clipping repeats a vertex where an edge passes through a corner: drop repeats.
        if (out.empty() || glm::any(glm::notEqual(out.back(), w))) out.push_back(w);
    }
    while (out.size() > 1 && glm::all(glm::equal(out.front(), out.back()))) out.pop_back();
    return out;
}

}  // namespace rb
