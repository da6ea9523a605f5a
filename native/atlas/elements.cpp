#include "atlas/elements.h"

#include "atlas/passive_triangles.h"

#include <algorithm>
#include <cmath>

#include "atlas/tile_polygon.h"

namespace rb {

namespace {

glm::vec2 snorm_pair(uint32_t packed) {  // GLSL unpackSnorm2x16
    const auto f = [](uint16_t b) { return std::clamp(float(int16_t(b)) / 32767.0f, -1.0f, 1.0f); };
    return {f(uint16_t(packed & 0xffffu)), f(uint16_t(packed >> 16))};
}

uint32_t pack_snorm_pair(int x, int y) {
    return uint32_t(uint16_t(int16_t(x))) | (uint32_t(uint16_t(int16_t(y))) << 16);
}

// The octahedron's lower half unfolded onto the square's corners, and back: the same map
// both ways (common.glsl elem_normal does it in place).
glm::vec2 octahedron_fold(glm::vec2 p) {
    return {(1.0f - std::abs(p.y)) * (p.x >= 0.0f ? 1.0f : -1.0f),
            (1.0f - std::abs(p.x)) * (p.y >= 0.0f ? 1.0f : -1.0f)};
}

}  // namespace

glm::vec3 decode_normal(uint32_t packed) {
    const glm::vec2 e = snorm_pair(packed);
    const float z = 1.0f - std::abs(e.x) - std::abs(e.y);
    return glm::normalize(glm::vec3(z < 0.0f ? octahedron_fold(e) : e, z));
}

uint32_t encode_normal(const glm::vec3& n) {
    const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    if (!(l1 > 0.0f)) return 0u;  // decodes as +z
    glm::vec2 p = glm::vec2(n) / l1;
    if (n.z < 0.0f) p = octahedron_fold(p);
    // Of the four codes around p, the one that decodes nearest n (half the error of rounding).
    const glm::vec3 u = glm::normalize(n);
    const glm::vec2 q = glm::clamp(p, -1.0f, 1.0f) * 32767.0f;
    uint32_t best = 0u;
    float best_dot = -2.0f;
    for (int dy = 0; dy <= 1; ++dy)
        for (int dx = 0; dx <= 1; ++dx) {
            const int x = std::clamp(int(std::floor(q.x)) + dx, -32767, 32767);
            const int y = std::clamp(int(std::floor(q.y)) + dy, -32767, 32767);
            const uint32_t code = pack_snorm_pair(x, y);
            const float d = glm::dot(decode_normal(code), u);
            if (d > best_dot) best_dot = d, best = code;
        }
    return best;
}

namespace {

glm::vec3 sample_image(const std::vector<glm::vec3>& img, int w, int h, glm::vec2 uv) {
    // Bilinear with repeat wrap, row 0 = v 0 (Blender's image.pixels order).
    float x = uv.x * w - 0.5f, y = uv.y * h - 0.5f;
    float fx = std::floor(x), fy = std::floor(y);
    float tx = x - fx, ty = y - fy;
    auto at = [&](int i, int j) {
        i = ((i % w) + w) % w;
        j = ((j % h) + h) % h;
        return img[static_cast<size_t>(j) * w + i];
    };
    int i = static_cast<int>(fx), j = static_cast<int>(fy);
    return glm::mix(glm::mix(at(i, j), at(i + 1, j), tx), glm::mix(at(i, j + 1), at(i + 1, j + 1), tx), ty);
}

template <class T>
T interp(const std::vector<T>& corners, size_t t, float u, float v) {
    return corners[3 * t] * (1.0f - u - v) + corners[3 * t + 1] * u + corners[3 * t + 2] * v;
}

// Tangent-space normal mapping as Blender's Normal Map node does it (Cycles
// svm_node_normal_map): B = sign * cross(N, T), n = normalize(T x + B y + N z), and
// strength blends from the unperturbed normal.
glm::vec3 mapped_normal(const Mesh& m, size_t t, float u, float v, glm::vec3 n) {
    glm::vec4 tan = interp(m.corner_tangents, t, u, v);
    glm::vec2 uv = interp(m.corner_texcoords, t, u, v);
    glm::vec3 c = sample_image(m.normal_map, m.normal_map_width, m.normal_map_height, uv) * 2.0f - 1.0f;
    glm::vec3 tt = glm::vec3(tan);
    tt = tt - n * glm::dot(n, tt);
    if (glm::dot(tt, tt) <= 1e-20f) return n;
    tt = glm::normalize(tt);
    glm::vec3 b = (tan.w < 0.0f ? -1.0f : 1.0f) * glm::cross(n, tt);
    glm::vec3 p = tt * c.x + b * c.y + n * c.z;
    if (glm::dot(p, p) <= 1e-20f) return n;
    p = glm::normalize(p);
    glm::vec3 r = n + (p - n) * std::max(m.normal_map_strength, 0.0f);
    return glm::dot(r, r) > 1e-20f ? glm::normalize(r) : n;
}


// Area (texels²) of the texel square ∩ the triangle in tile space.
double texel_coverage(const TriangleTile& tile, glm::ivec2 texel) {
    return square_coverage(tile, glm::dvec2(texel), 1.0);
}

// Element areas (paper 3: triangle area / occupied texels, refined): each element gets the
// part of the triangle its texel really covers, scaled so they sum to the triangle's area.
// Equal shares gave the outline texels (about half covered, and where irradiance peaks at
// contact edges) twice their weight, which gained ~1% energy per shot.
std::vector<double> element_areas(const TriangleTile& tile,
                                  const std::vector<glm::ivec2>& list, double area) {
    std::vector<double> out(list.size(), 0.0);
    double sum = 0.0;
    for (size_t i = 0; i < list.size(); ++i) sum += out[i] = texel_coverage(tile, list[i]);
    for (auto& a : out) a = sum > 0.0 ? a * area / sum : area / double(list.size());
    return out;
}

// The direction of n whatever its finite magnitude (a normal of length 1e20 overflowed the
// float dot product and normalised to zero: a black receiver); fallback where n has none
// (shorter than 1e-10).
glm::vec3 direction_or(glm::vec3 n, glm::vec3 fallback) {
    const float m = std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)});
    if (!(m > 1e-10f) || !std::isfinite(m)) return fallback;
    return glm::normalize(n / m);
}

}  // namespace

// Barycentrics of the element at a texel: the texel centre's, kept a quarter texel inside
// every edge. Outline texels (paper 3.1) have centres outside the triangle; putting them on
// the edge itself would place them exactly on a neighbouring surface's plane at a contact
// edge, where the form factor from that surface drops to 0 while its limit stays finite.
glm::vec2 element_barycentrics(const TriangleTile& tile, glm::ivec2 texel) {
    glm::dvec2 q0(tile.q[0]), q1(tile.q[1]), q2(tile.q[2]);
    glm::dvec2 c = glm::dvec2(texel) + 0.5 - q0, e1 = q1 - q0, e2 = q2 - q0;
    double det = e1.x * e2.y - e1.y * e2.x;
    double b[3];
    b[1] = (c.x * e2.y - c.y * e2.x) / det;
    b[2] = (e1.x * c.y - e1.y * c.x) / det;
    b[0] = 1.0 - b[1] - b[2];
    const double len[3] = {glm::length(q2 - q1), glm::length(q2 - q0), glm::length(q1 - q0)};  // opposite corner i
    double eps[3], free_sum = 0.0, fixed = 0.0;
    bool clamped[3];
    for (int i = 0; i < 3; ++i) {
        eps[i] = std::min(0.25 * len[i] / std::fabs(det), 0.3);  // distance 0.25 texel, barycentric units
        clamped[i] = b[i] < eps[i];
        if (clamped[i]) fixed += eps[i];
        else free_sum += b[i];
    }
    for (int i = 0; i < 3; ++i)
        b[i] = clamped[i] ? eps[i] : (free_sum > 0.0 ? b[i] * (1.0 - fixed) / free_sum : (1.0 - fixed) / 3.0);
    return {float(b[1]), float(b[2])};
}

void set_tile_map(GpuTri& gt, const TriangleTile& tile, const glm::dvec3& p0, const glm::dvec3& p1,
                  const glm::dvec3& p2) {
    // world = p0 + [p1-p0 p2-p0] M^-1 (q - q0), M = [q1-q0 q2-q0].
    glm::dmat2 mq(glm::dvec2(tile.q[1] - tile.q[0]), glm::dvec2(tile.q[2] - tile.q[0]));
    glm::dmat2 inv = glm::inverse(mq);
    glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    gt.texel_x = glm::vec4(glm::vec3(e1 * inv[0][0] + e2 * inv[0][1]), 0.0f);
    gt.texel_y = glm::vec4(glm::vec3(e1 * inv[1][0] + e2 * inv[1][1]), 0.0f);
}

ElementSet order_triangles(const Scene& scene, AtlasLayout& layout) {
    ElementSet set;
    set.global.resize(scene.meshes.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m) set.global[m].assign(scene.meshes[m].triangle_count(), -1);
    std::vector<std::vector<TriangleRef>> by_page(layout.pages.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m)
        for (size_t t = 0; t < layout.tiles[m].size(); ++t)
            if (layout.tiles[m][t].page >= 0) by_page[layout.tiles[m][t].page].push_back({int(m), int(t)});
    for (size_t p = 0; p < by_page.size(); ++p) {
        layout.pages[p].tri_begin = static_cast<int>(set.tri_refs.size());
        for (const auto& r : by_page[p]) {
            set.global[r.mesh][r.triangle] = static_cast<int>(set.tri_refs.size());
            set.tri_refs.push_back(r);
        }
        layout.pages[p].tri_end = static_cast<int>(set.tri_refs.size());
    }
    mark_passive_triangles(scene, set);
    return set;
}

std::vector<glm::vec4> raster_corners(const ElementSet& set, const AtlasLayout& layout) {
    std::vector<glm::vec4> corners;
    corners.reserve(set.tri_refs.size() * 3);
    for (size_t g = 0; g < set.tri_refs.size(); ++g) {
        const auto& tile = layout.tiles[set.tri_refs[g].mesh][set.tri_refs[g].triangle];
        for (int c = 0; c < 3; ++c) corners.emplace_back(tile.q[c], float(g), float(tile.page));
    }
    return corners;
}

void build_elements(const Scene& scene, const AtlasLayout& layout,
                    const std::vector<std::vector<int>>& occupancy, ElementSet& set,
                    const ElementStream* stream) {
    constexpr size_t k_stream_chunk = size_t(1) << 16;  // elements per chunk (whole triangles)
    const size_t n_tris = set.tri_refs.size();
    std::vector<std::vector<glm::ivec2>> texels(n_tris);  // occupied texels per triangle
    size_t total = 0;
    for (size_t p = 0; p < layout.pages.size(); ++p) {
        int s = layout.pages[p].size;
        const auto& img = occupancy[p];
        for (int y = 0; y < s; ++y)
            for (int x = 0; x < s; ++x) {
                const int g = img[static_cast<size_t>(y) * s + x];
                if (g < 0 || size_t(g) >= n_tris) continue;
                texels[size_t(g)].push_back({x, y});
                ++total;
            }
    }
    set.tris.resize(n_tris);
    set.clamped_reflectance.assign(scene.meshes.size(), 0);
    // Exact sizes: growth by doubling would hold up to twice the element array at its peak.
    size_t base = 0;  // global index of set.elems[0]: advances as chunks are streamed out
    if (stream) {
        stream->begin(total);
        set.elems.reserve(k_stream_chunk);
        set.emission.reserve(k_stream_chunk);
    } else {
        set.elems.reserve(set.elems.size() + total);
        set.emission.reserve(set.emission.size() + total);
    }
    auto flush = [&] {
        stream->chunk(base, set.elems, set.emission);
        base += set.elems.size();
        set.elems.clear();
        set.emission.clear();
    };
    for (size_t g = 0; g < n_tris; ++g) {
        const auto [mi, ti] = set.tri_refs[g];
        const Mesh& m = scene.meshes[mi];
        const auto& tile = layout.tiles[mi][ti];
        const glm::uvec3 idx = m.triangles[ti];
        glm::dvec3 p0(m.positions[idx.x]), p1(m.positions[idx.y]), p2(m.positions[idx.z]);
        glm::dvec3 cr = glm::cross(p1 - p0, p2 - p0);
        double area = 0.5 * glm::length(cr);
        glm::vec3 face_n = glm::vec3(glm::normalize(cr));
        const bool passive = set.passive[g] != 0;
        if (!passive) set.total_area += area;  // not part of the scene's physics
        const auto& list = texels[g];
        GpuTri& gt = set.tris[g];
        gt.p[0] = glm::vec4(glm::vec3(p0), 1.0f);
        gt.p[1] = glm::vec4(glm::vec3(p1), 1.0f);
        gt.p[2] = glm::vec4(glm::vec3(p2), 1.0f);
        if (stream && set.elems.size() >= k_stream_chunk) flush();
        gt.info = glm::ivec4(int(base + set.elems.size()), int(list.size()), tile.page, tile.size);
        gt.tile = glm::ivec4(tile.x0, tile.y0, 0, 0);
        set_tile_map(gt, tile, p0, p1, p2);
        const std::vector<double> areas = element_areas(tile, list, area);
        size_t k = 0;
        const bool nm = m.has_normal_map();
        for (const glm::ivec2 texel : list) {
            glm::vec2 uv = element_barycentrics(tile, texel);
            float u = uv.x, v = uv.y;
            glm::dvec3 x = p0 * double(1.0f - u - v) + p1 * double(u) + p2 * double(v);
            glm::vec3 n = m.corner_normals.empty() ? face_n : direction_or(interp(m.corner_normals, ti, u, v), face_n);
            if (nm) n = mapped_normal(m, ti, u, v, n);
            glm::vec3 rho = m.reflectance[ti];
            if (m.has_albedo_texture())
                rho *= sample_image(m.albedo, m.albedo_width, m.albedo_height, interp(m.corner_texcoords, ti, u, v));
            if (rho.x > 1.0f || rho.y > 1.0f || rho.z > 1.0f) ++set.clamped_reflectance[size_t(mi)];
            rho = glm::clamp(rho, glm::vec3(0.0f), glm::vec3(0.9999f));
            const float elem_area = float(areas[k++]);
            set.elems.push_back({glm::vec3(x), elem_area, encode_normal(n), uint32_t(g), rho, pack_texel(texel, passive)});
            // w: the element's area, which selection reads beside the residual (select_triangles.comp).
            set.emission.emplace_back(passive ? glm::vec3(0.0f) : m.emission[ti], elem_area);  // a duplicate's is its original's
        }
        std::vector<glm::ivec2>().swap(texels[g]);  // done with it: the lists shrink as elements grow
    }
    if (stream) {
        if (!set.elems.empty()) flush();
        std::vector<GpuElem>().swap(set.elems);
        std::vector<glm::vec4>().swap(set.emission);
    }
}

}  // namespace rb
