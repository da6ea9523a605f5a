#include "gpu/gl_handles.h"

#include <string>

#include "core/errors.h"

namespace rb::gpu {

void check_gl(const char* call) {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    std::string name;
    switch (e) {
        case GL_INVALID_ENUM: name = "GL_INVALID_ENUM"; break;
        case GL_INVALID_VALUE: name = "GL_INVALID_VALUE"; break;
        case GL_INVALID_OPERATION: name = "GL_INVALID_OPERATION"; break;
        case GL_OUT_OF_MEMORY: name = "GL_OUT_OF_MEMORY"; break;
        case GL_INVALID_FRAMEBUFFER_OPERATION: name = "GL_INVALID_FRAMEBUFFER_OPERATION"; break;
        default: name = "GL error 0x" + std::to_string(e);
    }
    while (glGetError() != GL_NO_ERROR) {
    }
    throw GpuError(call, name);
}

Buffer make_buffer(GLsizeiptr bytes, const void* data, GLbitfield flags) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    Buffer b(id);
    // Zero-sized storage is invalid in GL; keep one word so bindings stay legal.
    glNamedBufferStorage(id, bytes > 0 ? bytes : 16, bytes > 0 ? data : nullptr, flags);
    check_gl("glNamedBufferStorage");
    return b;
}

Texture make_texture_2d(GLenum internal_format, int width, int height) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    Texture t(id);
    glTextureStorage2D(id, 1, internal_format, width, height);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    check_gl("glTextureStorage2D");
    return t;
}

Framebuffer make_framebuffer() {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    return Framebuffer(id);
}

VertexArray make_vertex_array() {
    GLuint id = 0;
    glCreateVertexArrays(1, &id);
    return VertexArray(id);
}

Query make_query() {
    GLuint id = 0;
    glGenQueries(1, &id);
    return Query(id);
}

}  // namespace rb::gpu
