#include "gpu/visibility_pass.h"

#include <cmath>

#include "core/errors.h"
#include "gpu/shader_library.h"

namespace rb::gpu {

glm::mat3 frame_from_normal(const glm::vec3& n) {
    glm::vec3 a = std::fabs(n.x) > 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    glm::vec3 t = glm::normalize(glm::cross(a, n));
    glm::vec3 b = glm::cross(n, t);
    return glm::transpose(glm::mat3(t, b, n));  // columns t,b,n -> rows
}

OccluderRuns occluder_runs(const std::vector<bool>& occludes) {
    OccluderRuns r;
    for (size_t t = 0; t < occludes.size(); ++t) {
        if (!occludes[t]) continue;
        if (!r.first.empty() && size_t(r.first.back() + r.count.back()) == 3 * t) r.count.back() += 3;
        else {
            r.first.push_back(GLint(3 * t));
            r.count.push_back(3);
        }
    }
    return r;
}

void OccluderRuns::draw() const {
    if (first.size() == 1) glDrawArrays(GL_PATCHES, first[0], count[0]);
    else if (!first.empty()) glMultiDrawArrays(GL_PATCHES, first.data(), count.data(), GLsizei(first.size()));
}

namespace {

// The view's uniforms of a visibility program (tessellated or plain), bound. Its origin and
// frame are the ShotView's (gpu/shot_view.h), bound as uniform block 0 by the caller.
void set_view_uniforms(const Program& program, const VisibilityView& view, int resolution) {
    glUseProgram(program.id());
    set_uniform(program, "u_near_far", view.near_far);
    set_uniform(program, "u_mode", view.mode);
    set_uniform(program, "u_ortho_scale", view.ortho_scale);
    set_uniform(program, "u_vis_res", resolution);
}

}  // namespace

void bind_visibility_program(const Program& program, const VertexArray& vao, const VisibilityView& view, int resolution,
                             GLuint tri_buffer) {
    set_view_uniforms(program, view, resolution);
    glBindVertexArray(vao.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, tri_buffer);
    glPatchParameteri(GL_PATCH_VERTICES, 3);
}

VisibilityPass::VisibilityPass(int resolution)
    : m_resolution(resolution),
      m_program(make_program({"visibility.vert", "visibility.tesc", "visibility.tese", "visibility.frag"})),
      m_plain(make_program({"visibility_plain.vert", "visibility.frag"})),
      m_split(make_program({"map_split.comp"})),
      m_depth(make_texture_2d(GL_DEPTH_COMPONENT32F, resolution, resolution)),
      m_front(make_texture_2d(GL_R8, resolution, resolution)),
      m_fbo(make_framebuffer()),
      m_vao(make_vertex_array()) {
    glNamedFramebufferTexture(m_fbo.id(), GL_DEPTH_ATTACHMENT, m_depth.id(), 0);
    glNamedFramebufferTexture(m_fbo.id(), GL_COLOR_ATTACHMENT0, m_front.id(), 0);
    glNamedFramebufferDrawBuffer(m_fbo.id(), GL_COLOR_ATTACHMENT0);
    if (glCheckNamedFramebufferStatus(m_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GpuError("glCheckNamedFramebufferStatus(visibility map)", "incomplete framebuffer");
    check_gl("create visibility map");
}

void VisibilityPass::render(const VisibilityView& view, GLuint tri_buffer, const OccluderRuns& occluders, bool with_ids) {
    if (with_ids && !m_tri_ids) {
        // Made on the first lamp or sun shot: element shots never read it (4 bytes a texel,
        // 64 MB for the largest sun map).
        m_tri_ids = make_texture_2d(GL_R32I, m_resolution, m_resolution);
        glNamedFramebufferTexture(m_fbo.id(), GL_COLOR_ATTACHMENT1, m_tri_ids.id(), 0);
        check_gl("create visibility map triangle ids");
    }
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, with_ids ? GLenum(GL_COLOR_ATTACHMENT1) : GLenum(GL_NONE)};
    glNamedFramebufferDrawBuffers(m_fbo.id(), 2, buffers);
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo.id());
    glViewport(0, 0, m_resolution, m_resolution);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_CLAMP);      // never lose a surface to the near/far planes
    glEnable(GL_CLIP_DISTANCE0);
    glDisable(GL_CULL_FACE);       // back faces occlude as well
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    const float zero[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, zero);
    if (with_ids) {
        const GLint none[4] = {-1, -1, -1, -1};
        glClearBufferiv(GL_COLOR, 1, none);
    }
    bind_visibility_program(m_program, m_vao, view, m_resolution, tri_buffer);
    set_uniform(m_program, "u_light_shot", with_ids ? 1 : 0);
    if (occluders.lists) draw_split(view, tri_buffer, occluders, with_ids);
    else occluders.draw();
    glDisable(GL_CLIP_DISTANCE0);
    glDisable(GL_DEPTH_CLAMP);
    glDisable(GL_DEPTH_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

// The occluders in two draws (map_split.comp): those whose every edge spans at most the
// tessellation's angle from this view without the tessellation stages, the rest with them
// (m_program, bound with its uniforms by render). The same map: a level-1 patch is the
// triangle itself. A cluster shot's map at 209 k triangles 106 -> 69 ms; 50 k-triangle box
// room (bench_scaling's family) 47 -> 21 ms, identical maps but for float rounding.
void VisibilityPass::draw_split(const VisibilityView& view, GLuint tri_buffer, const OccluderRuns& occluders,
                                bool light_shot) {
    const GLuint header = GLuint(k_map_list_header), tess_first = GLuint(k_map_list_header + 3 * occluders.triangles);
    const GLuint commands[10] = {0, 1, header, 0, 0, 0, 1, tess_first, 0, 0};
    glNamedBufferSubData(occluders.lists, 0, sizeof commands, commands);
    glUseProgram(m_split.id());
    set_uniform(m_split, "u_mode", view.mode);
    set_uniform(m_split, "u_light_shot", light_shot ? 1 : 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, tri_buffer);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 31, occluders.lists);
    for (size_t r = 0; r < occluders.first.size(); ++r) {
        set_uniform(m_split, "u_first", int(occluders.first[r] / 3));
        set_uniform(m_split, "u_tri_count", int(occluders.count[r] / 3));
        dispatch_1d(size_t(occluders.count[r] / 3), 256);
    }
    glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_ELEMENT_ARRAY_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glVertexArrayElementBuffer(m_vao.id(), occluders.lists);
    glBindVertexArray(m_vao.id());
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, occluders.lists);
    set_view_uniforms(m_plain, view, m_resolution);
    glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, nullptr);
    glUseProgram(m_program.id());
    glDrawElementsIndirect(GL_PATCHES, GL_UNSIGNED_INT, reinterpret_cast<const void*>(5 * sizeof(GLuint)));
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glVertexArrayElementBuffer(m_vao.id(), 0);
}

}  // namespace rb::gpu
