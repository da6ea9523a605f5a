// A picture to look at: the scene rendered from a camera with the baked radiosity as its
// only shading (linear float RGBA, row 0 = bottom), on its own EGL context and thread.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/result.h"
#include "core/scene.h"

namespace rb::gpu {

struct Camera {
    glm::vec3 eye{0.0f, -3.0f, 1.0f}, target{0.0f}, up{0.0f, 0.0f, 1.0f};
    float vertical_fov_deg = 50.0f;
    int width = 640, height = 480;
};

// irradiance: the irradiance pages (what a surface receives, for the lux view) instead of
// the radiosity ones.
std::vector<float> render_preview(const Scene& scene, const Result& result, const Camera& camera,
                                  bool irradiance = false);

}  // namespace rb::gpu
