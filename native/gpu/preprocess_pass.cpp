#include "gpu/preprocess_pass.h"

#include "gpu/gl_handles.h"
#include "gpu/shader_library.h"

namespace rb::gpu {

std::vector<std::vector<int>> rasterize_occupancy(const AtlasLayout& layout,
                                                    const std::vector<glm::vec4>& corners) {
    Program prog = make_program({"preprocess.vert", "preprocess.frag"});
    Buffer buf = make_buffer(GLsizeiptr(corners.size() * sizeof(glm::vec4)), corners.data(), 0);
    VertexArray vao = make_vertex_array();
    Framebuffer fbo = make_framebuffer();
    std::vector<std::vector<int>> out(layout.pages.size());
    glUseProgram(prog.id());
    glBindVertexArray(vao.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buf.id());
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glLineWidth(1.0f);  // wider lines would map several texels to one texture coordinate (3.1)
    for (size_t p = 0; p < layout.pages.size(); ++p) {
        const auto& page = layout.pages[p];
        Texture tex = make_texture_2d(GL_R32I, page.size, page.size);
        glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, tex.id(), 0);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
        glViewport(0, 0, page.size, page.size);
        const GLint none[4] = {-1, -1, -1, -1};
        glClearBufferiv(GL_COLOR, 0, none);
        set_uniform(prog, "u_page_size", glm::vec2(float(page.size)));
        GLint first = page.tri_begin * 3;
        GLsizei count = (page.tri_end - page.tri_begin) * 3;
        // Polygon first, then its outline: the outline adds the texels whose centres the
        // polygon rule misses (paper 3.1, Fig. 4).
        glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        glDrawArrays(GL_TRIANGLES, first, count);
        glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        glDrawArrays(GL_TRIANGLES, first, count);
        glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        out[p].resize(size_t(page.size) * page.size);
        glGetTextureImage(tex.id(), 0, GL_RED_INTEGER, GL_INT, GLsizei(out[p].size() * sizeof(int)), out[p].data());
        check_gl("preprocess raster");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return out;
}

}  // namespace rb::gpu
