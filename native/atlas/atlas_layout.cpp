#include "atlas/atlas_layout.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rb {
namespace {

// Maps the triangle into a tile of edge s: the longest edge along the bottom, the opposite
// corner on the top row. Corners sit on texel centres of the inner region [1.5, s-1.5], so
// polygon plus outline rasterisation (paper 3.1) never touches the border texels.
void map_corners(const glm::vec3 p[3], int s, glm::vec2 out[3]) {
    int a = 0;
    float best = -1.0f;
    for (int i = 0; i < 3; ++i) {
        float l = glm::length(p[(i + 1) % 3] - p[i]);
        if (l > best) best = l, a = i;
    }
    int b = (a + 1) % 3, k = (a + 2) % 3;
    glm::dvec3 pa(p[a]), pb(p[b]), pk(p[k]);
    glm::dvec3 e = pb - pa;
    double len = glm::length(e);
    double t = glm::clamp(glm::dot(pk - pa, e) / (len * len), 0.0, 1.0);
    float lo = 1.5f, hi = float(s) - 1.5f;
    out[a] = {lo, lo};
    out[b] = {hi, lo};
    out[k] = {lo + float(t) * (hi - lo), hi};
}

// Buddy allocation of power-of-two squares in power-of-two pages: tiles placed in
// descending size order never fragment, so a page is full only when its area is used up.
struct PagePacker {
    int size;
    int next = 0;  // texels used so far, in Morton order (a multiple of every later tile's area)
    bool place(int tile, int& x, int& y) {
        int per_row = size / tile;
        int index = next / (tile * tile);
        if (index >= per_row * per_row) return false;
        // Morton (Z) order keeps larger earlier tiles aligned with smaller later ones.
        int tx = 0, ty = 0;
        for (int bit = 0; (1 << bit) < per_row; ++bit) {
            tx |= ((index >> (2 * bit)) & 1) << bit;
            ty |= ((index >> (2 * bit + 1)) & 1) << bit;
        }
        x = tx * tile, y = ty * tile;
        next = (index + 1) * tile * tile;
        return true;
    }
};

int page_size_for(long long area, int largest, int max_page) {
    int p = largest;
    while (p < max_page && static_cast<long long>(p) * p < area) p *= 2;
    return p;
}

}  // namespace

bool triangle_is_valid(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    for (const auto& v : {a, b, c})
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
    glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a), e2 = glm::dvec3(c) - glm::dvec3(a);
    double area2 = glm::length(glm::cross(e1, e2));
    double scale = std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e2 - e1, e2 - e1)});
    // float positions carry ~1e-7 relative error: below that the normal is noise.
    return area2 > 1e-12 * scale && area2 > 0.0;
}

bool too_far_to_resolve(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    for (const auto& v : {a, b, c})
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
    float far = 0.0f;
    for (const auto& v : {a, b, c}) far = std::max({far, std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
    const float size = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    return far >= 1e4f * size && far > 0.0f && (a != b || b != c);
}

namespace {

int pow2_tile(double need, const Settings& settings) {
    int s = settings.min_tile_size;
    while (s < settings.max_tile_size && s < need) s *= 2;
    return s;
}

// Tile edge that gives the triangle as many texels as its normal map spends on it: the
// triangle fills about half of the tile's inner (s-3)² texels.
int normal_map_tile(const Mesh& m, size_t t, const Settings& settings) {
    glm::vec2 a = m.corner_texcoords[3 * t], b = m.corner_texcoords[3 * t + 1], c = m.corner_texcoords[3 * t + 2];
    double uv_area = 0.5 * std::fabs(double((b - a).x) * (c - a).y - double((b - a).y) * (c - a).x);
    double texels = uv_area * m.normal_map_width * m.normal_map_height;
    return pow2_tile(std::sqrt(2.0 * texels) + 3.0, settings);
}

}  // namespace

double tile_density(const Mesh& m, const Settings& settings) {
    if (m.tile_size > 0 || (settings.match_normal_maps && m.has_normal_map())) return 0.0;
    return m.texels_per_metre > 0.0 ? m.texels_per_metre : settings.texels_per_metre;
}

std::vector<std::vector<int>> density_tile_sizes(const Scene& scene, const Settings& settings) {
    std::vector<std::vector<int>> out;
    bool any_map = false, any_fixed = false;
    for (const Mesh& m : scene.meshes) {
        any_map = any_map || m.has_normal_map();
        any_fixed = any_fixed || m.tile_size > 0 || m.texels_per_metre > 0.0;
    }
    if (settings.texels_per_metre <= 0.0 && !(settings.match_normal_maps && any_map) && !any_fixed) return out;
    for (const Mesh& m : scene.meshes) {
        std::vector<int> sizes;
        for (const auto& t : m.triangles) {
            glm::vec3 p[3] = {m.positions[t.x], m.positions[t.y], m.positions[t.z]};
            double longest = std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[1]), glm::length(p[0] - p[2])});
            int s = settings.tile_size;
            const double density = tile_density(m, settings);
            if (density > 0.0) s = pow2_tile(std::isfinite(longest) ? longest * density + 3.0 : 0.0, settings);
            if (settings.match_normal_maps && m.has_normal_map())
                s = normal_map_tile(m, sizes.size(), settings);
            if (m.tile_size > 0) s = std::max(m.tile_size, 1 << std::max(settings.shoot_level, 2));
            sizes.push_back(s);
        }
        out.push_back(std::move(sizes));
    }
    return out;
}

AtlasLayout layout_atlas(const Scene& scene, const Settings& settings,
                         const std::vector<std::vector<int>>& tile_sizes) {
    AtlasLayout out;
    out.tiles.resize(scene.meshes.size());
    out.skipped_in_mesh.assign(scene.meshes.size(), 0);
    out.skipped_far.assign(scene.meshes.size(), 0);
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        auto& tiles = out.tiles[m];
        tiles.assign(mesh.triangle_count(), {});
        std::vector<int> order;
        long long area = 0;
        int largest = 0;
        for (size_t t = 0; t < mesh.triangle_count(); ++t) {
            const auto& tri = mesh.triangles[t];
            const glm::vec3 &a = mesh.positions[tri.x], &b = mesh.positions[tri.y], &c = mesh.positions[tri.z];
            if (!triangle_is_valid(a, b, c)) {
                ++out.skipped;
                ++out.skipped_in_mesh[m];
                out.skipped_far[m] += too_far_to_resolve(a, b, c);
                continue;
            }
            int s = tile_sizes.empty() ? settings.tile_size : tile_sizes[m][t];
            tiles[t].size = s;
            area += static_cast<long long>(s) * s;
            largest = std::max(largest, s);
            order.push_back(static_cast<int>(t));
        }
        if (order.empty()) continue;
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return tiles[a].size > tiles[b].size; });
        PagePacker packer{page_size_for(area, largest, settings.max_page_size)};
        int page = static_cast<int>(out.pages.size());
        out.pages.push_back({static_cast<int>(m), packer.size, 0, 0});
        for (int t : order) {
            TriangleTile& tile = tiles[t];
            if (!packer.place(tile.size, tile.x0, tile.y0)) {
                long long left = 0;
                for (int u : order) left += (tiles[u].page < 0) ? (long long)tiles[u].size * tiles[u].size : 0;
                packer = PagePacker{page_size_for(left, tile.size, settings.max_page_size)};
                page = static_cast<int>(out.pages.size());
                out.pages.push_back({static_cast<int>(m), packer.size, 0, 0});
                packer.place(tile.size, tile.x0, tile.y0);
            }
            tile.page = page;
            const auto& tri = mesh.triangles[t];
            glm::vec3 p[3] = {mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z]};
            glm::vec2 local[3];
            map_corners(p, tile.size, local);
            for (int c = 0; c < 3; ++c) tile.q[c] = local[c] + glm::vec2(tile.x0, tile.y0);
        }
    }
    return out;
}

}  // namespace rb
