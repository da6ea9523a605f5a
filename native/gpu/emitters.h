// Lights that are not meshes: point lights, spots, luminaires (paper 3.2: light distribution
// textures) and parallel (sun) lights. Each is shot once, before any triangle, strongest
// first; its visibility comes from two hemispherical maps (or one orthographic map).
#pragma once

#include <map>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "core/settings.h"
#include "gpu/gl_handles.h"

namespace rb::gpu {

struct Emitter {
    enum class Kind { Point, Directional } kind = Kind::Point;
    std::string name;
    glm::vec3 position{0.0f};
    glm::vec3 intensity{0.0f};  // W/sr (photometric bake: cd) multiplier of the distribution
    int distribution = 0;       // 0 isotropic, 1 spot, 2 light distribution texture
    glm::vec3 axis{0, 0, -1}, r0{1, 0, 0}, u0{0, 1, 0};
    glm::vec3 spot{0.0f};       // cos(half angle), smoothstep width in cosine, cosine falloff (0/1)
    const Photometry* photometry = nullptr;
    glm::vec3 sun_dir{0, 0, -1}, sun_irradiance{0.0f};
    double power = 0.0;         // luminance-weighted emitted power (W, or lm); directional: 0 until shot
    bool sky = false;           // one of the uniform sky's directions (Scene::sky)
};

// Blender's spot as gather.comp evaluates it: (cos of the half angle, smoothstep width in
// cosine, cosine falloff 0/1), and the mask at cos t to the axis.
glm::vec3 spot_shape(float spot_size, float spot_blend, bool cosine_falloff);
double spot_mask(const glm::vec3& shape, double t);
// An area lamp's Spread (Mesh::spread) as gather.comp evaluates it: (tan a, the factor that
// keeps the power, 0), a = spread / 2.
glm::vec3 spread_shape(float spread);

// What a mesh's spot cone (Mesh::spot_masked) leaves out of its Lambertian emission, per
// triangle, luminance-weighted, W: exitance × area × the share of the triangle's Lambertian
// lobe outside the cone (directions counted from the triangle, as the gather masks them);
// 0 for triangles that emit nothing.
std::vector<double> cone_losses(const Mesh& m);

// A parallel light's power until it is shot: the most it can deliver to a scene of this
// bounding radius (irradiance over the bounding sphere's cross-section), luminance-weighted.
double directional_power_bound(const Emitter& e, double scene_radius);

// Builds the emitter list (strongest first). cd -> W/sr by 1/683 (paper eq. 12) unless the
// bake is photometric.
std::vector<Emitter> collect_emitters(const Scene& scene, const Settings& settings);

// One GL texture per distinct photometry (paper: the normalised LDT is reused by every
// luminaire with the same distribution).
class LdtTextures {
public:
    GLuint texture_for(const Photometry* p);  // uploads on first use
private:
    std::map<const Photometry*, Texture> m_textures;
};

}  // namespace rb::gpu
