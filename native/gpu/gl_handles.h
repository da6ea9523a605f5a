// RAII, move-only owners for OpenGL objects (DESIGN.md habit 6): no manual cleanup paths.
#pragma once

#include <utility>

#include <epoxy/gl.h>

namespace rb::gpu {

template <void (*Delete)(GLuint)>
class GlHandle {
public:
    GlHandle() = default;
    explicit GlHandle(GLuint id) : m_id(id) {}
    ~GlHandle() { reset(); }
    GlHandle(const GlHandle&) = delete;
    GlHandle& operator=(const GlHandle&) = delete;
    GlHandle(GlHandle&& o) noexcept : m_id(std::exchange(o.m_id, 0)) {}
    GlHandle& operator=(GlHandle&& o) noexcept {
        if (this != &o) {
            reset();
            m_id = std::exchange(o.m_id, 0);
        }
        return *this;
    }
    GLuint id() const { return m_id; }
    explicit operator bool() const { return m_id != 0; }
    void reset() {
        if (m_id) Delete(m_id);
        m_id = 0;
    }

private:
    GLuint m_id = 0;
};

namespace detail {
inline void del_buffer(GLuint id) { glDeleteBuffers(1, &id); }
inline void del_texture(GLuint id) { glDeleteTextures(1, &id); }
inline void del_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
inline void del_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
inline void del_query(GLuint id) { glDeleteQueries(1, &id); }
inline void del_program(GLuint id) { glDeleteProgram(id); }
}  // namespace detail

using Buffer = GlHandle<detail::del_buffer>;
using Texture = GlHandle<detail::del_texture>;
using Framebuffer = GlHandle<detail::del_framebuffer>;
using VertexArray = GlHandle<detail::del_vertex_array>;
using Query = GlHandle<detail::del_query>;
using Program = GlHandle<detail::del_program>;

Buffer make_buffer(GLsizeiptr bytes, const void* data, GLbitfield flags = GL_DYNAMIC_STORAGE_BIT);
Texture make_texture_2d(GLenum internal_format, int width, int height);
Framebuffer make_framebuffer();
VertexArray make_vertex_array();
Query make_query();

// Throws GpuError naming `call` if glGetError reports anything.
void check_gl(const char* call);

}  // namespace rb::gpu
