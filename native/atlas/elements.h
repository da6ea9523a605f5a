// Elements (paper 3: one per occupied texel) built on the CPU from the GPU's occupancy
// raster: position and normal from clamped barycentrics, reflectance (with the base-colour
// texture), normal-mapped shading normal (paper 3.3), area = triangle area / texel count.
// The structs mirror shaders/common.glsl (std430).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"
#include "core/scene.h"

namespace rb {

struct GpuTri {
    glm::vec4 p[3];
    glm::ivec4 info;  // first element, element count, page, tile size
    glm::ivec4 tile;  // tile origin x, y
    glm::vec4 texel_x, texel_y;  // world-space step of one texel along page x and y (affine map)
};

constexpr uint32_t k_texel_x_mask = 0x7fffu;     // (as common.glsl's elem_texel)
constexpr uint32_t k_calculation_bit = 0x8000u;  // a passive element (atlas/passive_triangles.h): no shot's
                                                  // energy check, no re-shooting, no energy sums

// A unit vector in 32 bits, octahedral (Cigolle et al. 2014, snorm16 x 2): within 1.3e-4 rad, 8
// bytes per element less than a vec4 (issue 10); common.glsl elem_normal decodes it.
uint32_t encode_normal(const glm::vec3& n);  // a zero vector packs as +z
glm::vec3 decode_normal(uint32_t packed);

struct GpuElem {
    glm::vec3 pos{0.0f};  // world position (m)
    float area = 0.0f;    // m²
    uint32_t normal = 0;  // shading normal (possibly normal-mapped): encode_normal
    uint32_t tri = 0;     // global triangle index
    glm::vec3 rho{0.0f};
    uint32_t texel = 0;   // page texel x | y << 16 (pages are at most 16384 texels wide), and
                          // k_calculation_bit on a passive element (calculation surface, in-place duplicate)
    glm::vec3 unit_normal() const { return decode_normal(normal); }
    glm::ivec2 texel_xy() const { return {int(texel & k_texel_x_mask), int(texel >> 16)}; }
    // Out of the transport and the energy sums (atlas/passive_triangles.h); elem_calculation
    // in shaders/common.glsl.
    bool passive() const { return (texel & k_calculation_bit) != 0; }
};
static_assert(sizeof(GpuElem) == 40, "GpuElem mirrors the std430 Elem of shaders/common.glsl");

inline uint32_t pack_texel(glm::ivec2 t, bool calculation = false) {
    return uint32_t(t.x) | (uint32_t(t.y) << 16) | (calculation ? k_calculation_bit : 0u);
}

// Barycentrics (u, v) of an element's position: its texel centre on the triangle, moved
// inside by a quarter texel where the centre lies outside (outline texels).
glm::vec2 element_barycentrics(const TriangleTile& tile, glm::ivec2 texel);

struct TriangleRef {
    int mesh = 0, triangle = 0;
};

struct ElementSet {
    std::vector<GpuTri> tris;             // global order: sorted by page
    std::vector<TriangleRef> tri_refs;    // global -> (mesh, triangle)
    std::vector<std::vector<int>> global; // [mesh][triangle] -> global index, -1 if skipped
    // Per element, sorted by triangle. The engine keeps them only while it builds its GPU
    // buffers (issue 10: memory); the GPU copy is the one the solve reads.
    std::vector<GpuElem> elems;
    std::vector<glm::vec4> emission;      // per element, W/m² (initial radiosity and residual); w: its area
    double total_area = 0.0;              // calculation surfaces left out
    // Per mesh: elements whose reflectance times albedo texture was above 1 and was clamped
    // (a surface cannot reflect more than it receives); the engine warns of them.
    std::vector<size_t> clamped_reflectance;
    // Per global triangle: receives light but takes no part in its transport (calculation
    // surfaces, in-place duplicates: atlas/passive_triangles.h). Per mesh: its duplicates,
    // and the mesh of the first original they duplicate (-1: none).
    std::vector<char> passive;
    std::vector<size_t> duplicates;
    std::vector<int> duplicate_of_mesh;
};

// Global triangle order (by page) and the per-vertex corner stream for the raster pass:
// for global triangle g, corners[3g + c] = (page texel x, y, g, page).
ElementSet order_triangles(const Scene& scene, AtlasLayout& layout);
std::vector<glm::vec4> raster_corners(const ElementSet& set, const AtlasLayout& layout);

// The tile map is affine: texel_x / texel_y are the world steps of one page texel along x
// and y, so world(q) = p0 + texel_x (q - q0).x + texel_y (q - q0).y.
void set_tile_map(GpuTri& gt, const TriangleTile& tile, const glm::dvec3& p0, const glm::dvec3& p1,
                  const glm::dvec3& p2);

// Where build_elements hands its elements when they are not to be kept in the set: begin
// gets the total before any element is made, chunk each run of whole triangles' elements
// (first global index, elements, their emission). The engine streams them to the GPU, so
// the CPU never holds them all beside the GPU's copy (issue 10, memory).
struct ElementStream {
    std::function<void(size_t total)> begin;
    std::function<void(size_t first, const std::vector<GpuElem>& elems, const std::vector<glm::vec4>& emission)> chunk;
};

// occupancy[page]: per texel the global triangle it belongs to, -1 for none (raster pass).
// Within a triangle, elements are in row order of their texels. With a stream, set.elems and
// set.emission are left empty.
void build_elements(const Scene& scene, const AtlasLayout& layout,
                    const std::vector<std::vector<int>>& occupancy, ElementSet& set,
                    const ElementStream* stream = nullptr);

}  // namespace rb
