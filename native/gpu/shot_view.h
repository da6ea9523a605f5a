// The shot in progress as the shaders read it (common.glsl ShotView, uniform block 0): the
// view a map is drawn from and what the shooter shoots. Written by the CPU for lamps, the
// sun, blocks of triangles shot in several and probes, on the GPU for cluster shots and
// one-block triangle shots (shot_view.comp), so that those need no read-back (issue 10).
#pragma once

#include <glm/glm.hpp>

#include "gpu/gl_handles.h"
#include "gpu/visibility_pass.h"

namespace rb::gpu {

constexpr GLuint k_shot_view_binding = 0;  // uniform block binding (not a storage binding)

struct ShotView {
    glm::vec3 origin{0.0f};
    float valid = 1.0f;        // 0: nothing to shoot (maps and receiver lists stay empty)
    glm::vec4 frame_t[3]{};    // the frame's columns, each padded to a vec4 (std140 mat3)
    glm::vec3 normal{0.0f};    // shooter element normal and area (MODE_ELEMENT)
    float area = 0.0f;
    glm::vec3 radiosity{0.0f}; // its unshot radiosity, W/m²
    float sub_norm = 0.0f;     // a cluster's spread area / power
};
static_assert(sizeof(ShotView) == 96, "ShotView must match common.glsl's std140 layout");

inline ShotView shot_view_of(const VisibilityView& v) {
    ShotView s;
    s.origin = v.origin;
    for (int c = 0; c < 3; ++c) s.frame_t[c] = glm::vec4(v.frame_t[c], 0.0f);
    return s;
}

inline Buffer make_shot_view_buffer() { return make_buffer(GLsizeiptr(sizeof(ShotView)), nullptr); }

// Writes s into buffer and binds it as uniform block 0. The barrier orders this write after
// shot_view.comp's shader write of the same buffer.
inline void upload_shot_view(const Buffer& buffer, const ShotView& s) {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glNamedBufferSubData(buffer.id(), 0, GLsizeiptr(sizeof s), &s);
    glBindBufferBase(GL_UNIFORM_BUFFER, k_shot_view_binding, buffer.id());
}

}  // namespace rb::gpu
