#include "gpu/post_pass.h"

#include "gpu/shader_library.h"

namespace rb::gpu {

PostPass::PostPass()
    : m_scatter(make_program({"scatter.comp"})), m_dilate(make_program({"dilate.comp"})) {}

std::vector<float> PostPass::page_image(const AtlasPage& page, const std::vector<int>& owner, int first,
                                        int count, GLuint elems, GLuint values, const glm::vec3& ambient,
                                        bool weight_by_rho, int passes) {
    const int s = page.size;
    Texture a = make_texture_2d(GL_RGBA32F, s, s), b = make_texture_2d(GL_RGBA32F, s, s);
    Texture own = make_texture_2d(GL_R32I, s, s);
    glTextureSubImage2D(own.id(), 0, 0, 0, s, s, GL_RED_INTEGER, GL_INT, owner.data());
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(a.id(), 0, GL_RGBA, GL_FLOAT, zero);

    glUseProgram(m_scatter.id());
    set_uniform(m_scatter, "u_first", first);
    set_uniform(m_scatter, "u_count", count);
    set_uniform(m_scatter, "u_ambient", ambient);
    set_uniform(m_scatter, "u_weight_by_rho", weight_by_rho ? 1 : 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, elems);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, values);
    glBindImageTexture(0, a.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    dispatch_1d(size_t(count), 64);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);

    glUseProgram(m_dilate.id());
    set_uniform(m_dilate, "u_size", s);
    glBindImageTexture(2, own.id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32I);
    GLuint src = a.id(), dst = b.id();
    for (int i = 0; i < passes; ++i) {
        glBindImageTexture(0, src, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
        glBindImageTexture(1, dst, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        glDispatchCompute(GLuint((s + 7) / 8), GLuint((s + 7) / 8), 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
        std::swap(src, dst);
    }
    std::vector<float> out(size_t(s) * s * 4);
    glGetTextureImage(src, 0, GL_RGBA, GL_FLOAT, GLsizei(out.size() * sizeof(float)), out.data());
    check_gl("post-process page");
    return out;
}

}  // namespace rb::gpu
