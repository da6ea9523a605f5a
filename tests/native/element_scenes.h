// Triangles for the CPU-side cluster tests, built straight into rb::ElementSet.
#pragma once

#include <glm/glm.hpp>

#include "atlas/elements.h"

namespace rb::test {

inline GpuTri tri(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    GpuTri t{};
    t.p[0] = glm::vec4(a, 1.0f);
    t.p[1] = glm::vec4(b, 1.0f);
    t.p[2] = glm::vec4(c, 1.0f);
    return t;
}

}  // namespace rb::test
