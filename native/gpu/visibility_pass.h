// Visibility from a shooter (paper 3): the scene rendered into a depth map with the
// stereographic hemisphere projection (or orthographic, for parallel light).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "gpu/gl_handles.h"

namespace rb::gpu {

struct VisibilityView {
    glm::vec3 origin{0.0f};
    glm::mat3 frame_t{1.0f};  // rows: tangent, bitangent, normal (as GLSL mat3 * v)
    glm::vec2 near_far{0.0f, 1.0f};
    int mode = 0;             // MODE_* of common.glsl
    glm::vec3 ortho_scale{1.0f};
};

// The triangles that occlude, as runs of the Tri buffer: all of them but the calculation
// surfaces' (core/scene.h), which receive light and cast no shadow. A mesh's triangles are
// contiguous within a page (atlas/elements.h), so a handful of runs; one draw call
// (glMultiDrawArrays) either way.
struct OccluderRuns {
    std::vector<GLint> first;    // in vertices (3 per triangle)
    std::vector<GLsizei> count;
    // Where VisibilityPass::render may split them per view into plain and tessellated
    // triangles (map_split.comp): a buffer of map_list_bytes(triangles), not owned; 0: all
    // tessellated (the shadow-boundary detector's draws).
    GLuint lists = 0;
    size_t triangles = 0;
    void draw() const;           // GL_PATCHES, the visibility program bound
};
OccluderRuns occluder_runs(const std::vector<bool>& occludes);
// Two indirect draw commands and two index lists of 3 per triangle (map_split.comp).
constexpr size_t k_map_list_header = 16;  // words before the first index
inline size_t map_list_bytes(size_t triangles) { return (k_map_list_header + 6 * triangles) * sizeof(GLuint); }

// Frame whose third row is n (any tangent): v -> (t·v, b·v, n·v).
glm::mat3 frame_from_normal(const glm::vec3& n);

// Uses the visibility program (visibility.vert/.tesc/.tese/.frag) for this view, with the
// scene's triangle buffer: shared by the map and the shadow-boundary detector. The view's
// origin and frame are read from the ShotView bound as uniform block 0 (gpu/shot_view.h).
void bind_visibility_program(const Program& program, const VertexArray& vao, const VisibilityView& view, int resolution,
                             GLuint tri_buffer);

class VisibilityPass {
public:
    explicit VisibilityPass(int resolution);
    // Renders the occluding triangles of the Tri buffer (binding 0 layout of common.glsl);
    // with_ids also writes which triangle is nearest per texel (-1: none), which lamp and
    // sun shots test their receivers' rays against (gather.comp ray_blocked). Element
    // shots leave it out: the extra 4 bytes per fragment of every map they render.
    void render(const VisibilityView& view, GLuint tri_buffer, const OccluderRuns& occluders, bool with_ids = false);
    GLuint depth_texture() const { return m_depth.id(); }
    GLuint front_texture() const { return m_front.id(); }  // R8: 1 where a front face is nearest
    GLuint tri_texture() const { return m_tri_ids.id(); }   // R32I, after a render with ids (else 0)
    int resolution() const { return m_resolution; }

private:
    void draw_split(const VisibilityView& view, GLuint tri_buffer, const OccluderRuns& occluders, bool light_shot);

    int m_resolution;
    Program m_program;
    Program m_plain;   // visibility_plain.vert: the triangles no edge of which needs splitting
    Program m_split;   // map_split.comp
    Texture m_depth;
    Texture m_front;
    Texture m_tri_ids;
    Framebuffer m_fbo;
    VertexArray m_vao;
};

}  // namespace rb::gpu
