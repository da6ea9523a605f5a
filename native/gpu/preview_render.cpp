#include "gpu/preview_render.h"

#include <exception>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "core/errors.h"
#include "gpu/egl_context.h"
#include "gpu/gl_handles.h"
#include "gpu/shader_library.h"

namespace rb::gpu {
namespace {

// Corner stream per page: position and atlas UV of every triangle corner on that page.
std::vector<std::vector<glm::vec4>> page_corners(const Scene& scene, const Result& result) {
    std::vector<std::vector<glm::vec4>> out(result.pages.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m)
        for (size_t t = 0; t < scene.meshes[m].triangle_count(); ++t) {
            const auto& tile = result.layout.tiles[m][t];
            if (tile.page < 0) continue;
            float s = float(result.pages[tile.page].size);
            for (int c = 0; c < 3; ++c) {
                glm::vec3 p = scene.meshes[m].positions[scene.meshes[m].triangles[t][c]];
                out[tile.page].emplace_back(p, tile.q[c].x / s);
                out[tile.page].emplace_back(tile.q[c].y / s, 0.0f, 0.0f, 0.0f);
            }
        }
    return out;
}

std::vector<float> render_on_this_thread(const Scene& scene, const Result& result, const Camera& cam, bool irradiance) {
    EglContext ctx;
    Program prog = make_program({"view.vert", "view.frag"});
    Texture color = make_texture_2d(GL_RGBA32F, cam.width, cam.height);
    Texture depth = make_texture_2d(GL_DEPTH_COMPONENT32F, cam.width, cam.height);
    Framebuffer fbo = make_framebuffer();
    glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
    glNamedFramebufferTexture(fbo.id(), GL_DEPTH_ATTACHMENT, depth.id(), 0);
    VertexArray vao = make_vertex_array();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
    glViewport(0, 0, cam.width, cam.height);
    const float bg[4] = {0.0f, 0.0f, 0.0f, 0.0f}, one = 1.0f;
    glClearBufferfv(GL_COLOR, 0, bg);
    glClearBufferfv(GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    // Receivers are one-sided: back faces show nothing, so the camera can look through
    // the near wall of a room from outside.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glUseProgram(prog.id());
    glm::mat4 proj = glm::perspective(glm::radians(cam.vertical_fov_deg), float(cam.width) / float(cam.height),
                                      0.01f * glm::length(cam.eye - cam.target), 100.0f * glm::length(cam.eye - cam.target));
    set_uniform(prog, "u_view_proj", proj * glm::lookAt(cam.eye, cam.target, cam.up));
    set_uniform(prog, "u_page", 0);
    glBindVertexArray(vao.id());
    auto corners = page_corners(scene, result);
    for (size_t p = 0; p < result.pages.size(); ++p) {
        if (corners[p].empty()) continue;
        const auto& page = result.pages[p];
        Texture tex = make_texture_2d(GL_RGBA32F, page.size, page.size);
        const std::vector<float> image = result.page_image(int(p), irradiance);
        glTextureSubImage2D(tex.id(), 0, 0, 0, page.size, page.size, GL_RGBA, GL_FLOAT, image.data());
        glTextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        Buffer buf = make_buffer(GLsizeiptr(corners[p].size() * sizeof(glm::vec4)), corners[p].data(), 0);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buf.id());
        glBindTextureUnit(0, tex.id());
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(corners[p].size() / 2));
        glFinish();
    }
    std::vector<float> out(size_t(cam.width) * cam.height * 4);
    glGetTextureImage(color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(out.size() * sizeof(float)), out.data());
    check_gl("render_preview");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return out;
}

}  // namespace

std::vector<float> render_preview(const Scene& scene, const Result& result, const Camera& camera, bool irradiance) {
    if (camera.width < 1 || camera.height < 1 || camera.width > 8192 || camera.height > 8192)
        throw InputError("camera size must be in [1, 8192]");
    if (result.layout.tiles.size() != scene.meshes.size())
        throw InputError("result does not belong to this scene (mesh count differs)");
    for (size_t m = 0; m < scene.meshes.size(); ++m)
        if (result.layout.tiles[m].size() != scene.meshes[m].triangle_count())
            throw InputError("result does not belong to this scene (mesh " + std::to_string(m) + " has " +
                             std::to_string(scene.meshes[m].triangle_count()) + " triangles, the result " +
                             std::to_string(result.layout.tiles[m].size()) + ")");
    std::vector<float> out;
    std::exception_ptr error;
    // Own thread, own context: the caller's GL state (Blender's) is never touched.
    std::thread t([&] {
        try {
            out = render_on_this_thread(scene, result, camera, irradiance);
        } catch (...) {
            error = std::current_exception();
        }
    });
    t.join();
    if (error) std::rethrow_exception(error);
    return out;
}

}  // namespace rb::gpu
