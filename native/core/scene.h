// Scene description handed to the solver: triangle meshes, point lights, luminaires.
// Radiometric SI units throughout (see DESIGN.md): emission is Lambertian exitance in W/m²,
// point-light intensity in W/sr, positions in metres, world space right-handed, Z up.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace rb {

struct Photometry;  // native/photometry/photometry.h

// Blender's spot cone: zero outside the cone of full angle spot_size about axis, smoothstep
// over the outer spot_blend fraction of the cone's cosine range.
struct SpotCone {
    glm::vec3 axis{0.0f, 0.0f, -1.0f};
    float spot_size = 0.785398f;  // full cone angle, radians
    float spot_blend = 0.15f;     // [0, 1]
    // Cycles up to 3.6 multiplies the spot mask by cos(angle to the axis); 4.x does not.
    bool cosine_falloff = true;
};

// Whether a triangle's emission (W/m² per channel) makes it a light source.
inline bool emits(const glm::vec3& e) { return e.x > 0.0f || e.y > 0.0f || e.z > 0.0f; }

struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;   // world space, metres
    std::vector<glm::uvec3> triangles;  // indices into positions
    // Per-corner shading normals (3 per triangle, corner order of `triangles`); empty = flat.
    std::vector<glm::vec3> corner_normals;
    // Tile edge for every triangle of this mesh, 0 = Settings' (tile_size or texel density).
    // For meshes whose lightmap nobody reads, e.g. the add-on's sphere lamps: a small tile
    // shoots from few blocks (the engine raises it to 2^shoot_level: at least one block).
    int tile_size = 0;
    // This mesh's texel density, texels per metre (0 = Settings::texels_per_metre): the
    // add-on's per-object multiplier and override (issue 13). tile_size, when set, wins.
    double texels_per_metre = 0.0;
    // A spot lamp with a radius (issue 12: the add-on's sphere lamp of a SPOT, soft shadows):
    // the light leaving a point of the mesh toward x is its Lambertian emission times the
    // cone's mask of the direction from that point to x, as Cycles masks a spot's sphere
    // light by the direction from the sampled light point. Off: Lambertian.
    bool spot_masked = false;
    SpotCone spot_cone;
    // An area lamp's Spread (issue 12), full angle in radians, pi = Lambertian: Cycles' soft-box
    // grid, radiance times max(tan a - tan t, 0) / (tan a - a) at angle t to the normal
    // (a = spread / 2), which keeps the emitted power.
    float spread = 3.14159265f;
    bool spread_masked() const { return spread < 3.1415926f; }
    std::vector<glm::vec3> reflectance;  // per triangle, each channel in [0,1)
    std::vector<glm::vec3> emission;     // per triangle, W/m² exitance, >= 0
    // Optional base-colour texture: per-corner texture coordinates (3 per triangle) and a
    // linear RGB image (row 0 = v 0); when present it multiplies `reflectance` per element.
    std::vector<glm::vec2> corner_texcoords;
    int albedo_width = 0, albedo_height = 0;
    std::vector<glm::vec3> albedo;  // albedo_width * albedo_height texels, linear, in [0,1)
    // Optional tangent-space normal map (issue 5): per-corner tangents (xyz, w = bitangent sign)
    // in Blender's convention, and an RGB image with components in [0,1] encoding [-1,1].
    std::vector<glm::vec4> corner_tangents;
    int normal_map_width = 0, normal_map_height = 0;
    std::vector<glm::vec3> normal_map;
    float normal_map_strength = 1.0f;
    // A calculation surface (issue 15: a work plane at 0.75 m where a lighting designer reads
    // lux): it receives light like any surface but is left out of every visibility map (it
    // casts no shadow), its reflectance is 0 (it does not bounce), and it counts in no
    // scene-wide sum (area, mean reflectance, the shots' energy check), so the rest of the
    // bake is the same with it or without it. It cannot emit.
    bool calculation_surface = false;

    size_t triangle_count() const { return triangles.size(); }
    double triangle_area(size_t t) const {
        const glm::uvec3 v = triangles[t];
        return 0.5 * glm::length(glm::cross(glm::dvec3(positions[v.y]) - glm::dvec3(positions[v.x]),
                                            glm::dvec3(positions[v.z]) - glm::dvec3(positions[v.x])));
    }
    bool has_albedo_texture() const { return !albedo.empty(); }
    bool has_normal_map() const { return !normal_map.empty(); }
};

struct PointLight {
    std::string name;
    glm::vec3 position{0.0f};
    glm::vec3 intensity{0.0f};  // W/sr per channel, isotropic
};

// Blender-style spot: intensity on the axis, zero outside the cone of full angle spot_size,
// smoothstep over the outer spot_blend fraction of the cone's cosine range.
struct SpotLight {
    std::string name;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};
    glm::vec3 intensity{0.0f};  // W/sr on the axis
    float spot_size = 0.785398f;  // full cone angle, radians
    float spot_blend = 0.15f;     // [0, 1]
    // Cycles up to 3.6 multiplies the spot mask by cos(angle to the axis); 4.x does not.
    bool cosine_falloff = true;
};

// Parallel light (Blender's sun): irradiance on a surface facing it.
struct DirectionalLight {
    std::string name;
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // direction the light travels
    glm::vec3 irradiance{0.0f};              // W/m² per channel
};

// Uniform sky (Blender's world colour): radiance from every direction, shot as `directions`
// parallel lights of equal solid angle (a Fibonacci sphere), each of irradiance
// radiance * 4π / directions on a surface facing it, so that an open surface facing up
// receives π * radiance and occluders cast the sky's soft shadow.
struct SkyLight {
    glm::vec3 radiance{0.0f};  // W/m²/sr per channel
    int directions = 128;
};

// A luminaire with a measured light distribution (paper 3.2).
struct Luminaire {
    std::string name;
    glm::vec3 position{0.0f};
    // Luminaire frame (paper's n0, r0, u0 as columns): n0 = nadir direction (γ = 0),
    // r0 = C0 direction, u0 = C90 direction. Default: nadir -Z, C0 +X, C90 +Y.
    glm::mat3 orientation{glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
    std::shared_ptr<const Photometry> photometry;
    float scale = 1.0f;           // multiplies the file's candela values
    glm::vec3 color{1.0f};        // per-channel weight
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<PointLight> point_lights;
    std::vector<SpotLight> spot_lights;
    std::vector<DirectionalLight> directional_lights;
    std::vector<Luminaire> luminaires;
    SkyLight sky;

    size_t triangle_count() const;
    bool has_sky() const { return sky.radiance.x > 0.0f || sky.radiance.y > 0.0f || sky.radiance.z > 0.0f; }
};

}  // namespace rb
