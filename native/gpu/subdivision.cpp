#include "gpu/subdivision.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <queue>

#include "core/errors.h"
#include "gpu/buffer_io.h"
#include "gpu/shader_library.h"
#include "gpu/shot_view.h"

namespace rb::gpu {

ShadowBoundaryDetector::ShadowBoundaryDetector(int resolution)
    : m_resolution(resolution),
      m_depth_program(make_program({"visibility.vert", "visibility.tesc", "visibility.tese", "visibility.frag"})),
      m_count_program(make_program({"visibility.vert", "visibility.tesc", "visibility.tese", "boundary_count.frag"})),
      m_depth(make_texture_2d(GL_DEPTH_COMPONENT32F, resolution, resolution)),
      m_nearest(make_texture_2d(GL_R32I, resolution, resolution)),
      m_depth_fbo(make_framebuffer()),
      m_count_fbo(make_framebuffer()),
      m_vao(make_vertex_array()),
      m_view(make_shot_view_buffer()) {
    glNamedFramebufferTexture(m_depth_fbo.id(), GL_DEPTH_ATTACHMENT, m_depth.id(), 0);
    glNamedFramebufferTexture(m_depth_fbo.id(), GL_COLOR_ATTACHMENT1, m_nearest.id(), 0);
    const GLenum ids_only[2] = {GL_NONE, GL_COLOR_ATTACHMENT1};  // visibility.frag's o_tri
    glNamedFramebufferDrawBuffers(m_depth_fbo.id(), 2, ids_only);
    if (glCheckNamedFramebufferStatus(m_depth_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GpuError("glCheckNamedFramebufferStatus(shadow boundary map)", "incomplete framebuffer");
    // Without attachments a framebuffer rasterises at its default size (GL 4.3).
    glNamedFramebufferParameteri(m_count_fbo.id(), GL_FRAMEBUFFER_DEFAULT_WIDTH, resolution);
    glNamedFramebufferParameteri(m_count_fbo.id(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, resolution);
    glNamedFramebufferDrawBuffer(m_count_fbo.id(), GL_NONE);
    if (glCheckNamedFramebufferStatus(m_count_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GpuError("glCheckNamedFramebufferStatus(shadow boundary counts)", "incomplete framebuffer");
    check_gl("create shadow boundary detector");
}

std::vector<float> ShadowBoundaryDetector::visible_ratio(const VisibilityView& view, GLuint tri_buffer,
                                                         int tri_count, const OccluderRuns& occluders,
                                                         float depth_tolerance, bool light_shot,
                                                         int min_fragments, float light_extent,
                                                         std::vector<float>* penumbra) {
    std::vector<float> ratio(size_t(std::max(tri_count, 0)), -1.0f);
    if (tri_count <= 0) return ratio;
    if (tri_count > m_count_capacity) {
        m_counts = make_buffer(GLsizeiptr(3 * size_t(tri_count) * sizeof(GLuint)), nullptr);
        m_count_capacity = tri_count;
    }
    const GLuint start[3] = {0u, 0u, 0xffffffffu};  // n_r, n_v, narrowest penumbra (atomicMin)
    glClearNamedBufferSubData(m_counts.id(), GL_RGB32UI, 0, GLsizeiptr(3 * size_t(tri_count) * sizeof(GLuint)),
                              GL_RGB_INTEGER, GL_UNSIGNED_INT, start);
    glViewport(0, 0, m_resolution, m_resolution);
    glEnable(GL_DEPTH_CLAMP);
    glEnable(GL_CLIP_DISTANCE0);
    glDisable(GL_CULL_FACE);
    // The occluders' depth, as the visibility map would hold it.
    glBindFramebuffer(GL_FRAMEBUFFER, m_depth_fbo.id());
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    const GLint none[4] = {-1, -1, -1, -1};
    glClearBufferiv(GL_COLOR, 1, none);
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    upload_shot_view(m_view, shot_view_of(view));
    bind_visibility_program(m_depth_program, m_vao, view, m_resolution, tri_buffer);
    set_uniform(m_depth_program, "u_light_shot", light_shot ? 1 : 0);
    occluders.draw();
    glDisable(GL_DEPTH_TEST);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    // Every triangle, counted against it (order-independent: no depth is written).
    glBindFramebuffer(GL_FRAMEBUFFER, m_count_fbo.id());
    bind_visibility_program(m_count_program, m_vao, view, m_resolution, tri_buffer);
    set_uniform(m_count_program, "u_depth_tol", depth_tolerance);
    set_uniform(m_count_program, "u_light_shot", light_shot ? 1 : 0);
    set_uniform(m_count_program, "u_light_extent", penumbra ? light_extent : 0.0f);
    set_uniform(m_count_program, "u_view_origin", view.origin);
    glBindTextureUnit(0, m_depth.id());
    glBindTextureUnit(1, m_nearest.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 31, m_counts.id());
    glDrawArrays(GL_PATCHES, 0, 3 * tri_count);
    glBindTextureUnit(0, 0);
    glBindTextureUnit(1, 0);
    glDisable(GL_CLIP_DISTANCE0);
    glDisable(GL_DEPTH_CLAMP);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    const auto counts = read_buffer<GLuint>(m_counts.id(), 3 * size_t(tri_count));
    if (penumbra) penumbra->assign(size_t(tri_count), std::numeric_limits<float>::infinity());
    for (int t = 0; t < tri_count; ++t) {
        const GLuint nr = counts[3 * size_t(t)], nv = counts[3 * size_t(t) + 1], w = counts[3 * size_t(t) + 2];
        if (int(nr) >= min_fragments) ratio[size_t(t)] = float(nv) / float(nr);
        if (penumbra && w != 0xffffffffu) {
            float width;
            std::memcpy(&width, &w, sizeof(width));
            (*penumbra)[size_t(t)] = width;
        }
    }
    check_gl("shadow boundary detection");
    return ratio;
}

void ShadowBoundaryDetector::mark_boundaries(const VisibilityView& view, GLuint tri_buffer,
                                             const OccluderRuns& occluders, const Settings& settings,
                                             bool light_shot, std::vector<char>& flag, float light_extent,
                                             const std::vector<float>* texel, std::vector<char>* wide) {
    const bool widths = light_extent > 0.0f && texel != nullptr;
    std::vector<float> penumbra;
    const auto ratio = visible_ratio(view, tri_buffer, int(flag.size()), occluders, float(settings.depth_tolerance),
                                     light_shot, 4, light_extent, widths ? &penumbra : nullptr);
    for (size_t t = 0; t < flag.size(); ++t) {
        if (ratio[t] < float(settings.subdivision_lower) || ratio[t] > float(settings.subdivision_upper)) continue;
        if (!widths || penumbra[t] <= k_resolved_penumbra * (*texel)[t])
            flag[t] = 1;
        else if (wide)
            (*wide)[t] = 1;
    }
}

int refine_levels(const Scene& scene, const std::vector<TriangleRef>& flagged, int max_level,
                  std::vector<std::vector<int>>& levels) {
    int changed = 0;
    std::queue<TriangleRef> todo;
    for (const auto& r : flagged)
        if (levels[r.mesh][r.triangle] < max_level) {
            ++levels[r.mesh][r.triangle];
            ++changed;
            todo.push(r);
        }
    // Balance (Baum et al.): neighbours sharing an edge differ by at most one level.
    std::vector<std::map<std::pair<unsigned, unsigned>, std::vector<int>>> edges(scene.meshes.size());
    auto edge_map = [&](int m) -> auto& {
        auto& e = edges[m];
        if (e.empty())
            for (size_t t = 0; t < scene.meshes[m].triangles.size(); ++t) {
                const auto& tri = scene.meshes[m].triangles[t];
                for (int c = 0; c < 3; ++c) {
                    unsigned a = tri[c], b = tri[(c + 1) % 3];
                    e[{std::min(a, b), std::max(a, b)}].push_back(int(t));
                }
            }
        return e;
    };
    while (!todo.empty()) {
        TriangleRef r = todo.front();
        todo.pop();
        const auto& tri = scene.meshes[r.mesh].triangles[r.triangle];
        auto& e = edge_map(r.mesh);
        for (int c = 0; c < 3; ++c) {
            unsigned a = tri[c], b = tri[(c + 1) % 3];
            for (int n : e[{std::min(a, b), std::max(a, b)}]) {
                int& ln = levels[r.mesh][n];
                if (ln < levels[r.mesh][r.triangle] - 1) {
                    ln = levels[r.mesh][r.triangle] - 1;
                    ++changed;
                    todo.push({r.mesh, n});
                }
            }
        }
    }
    return changed;
}

std::vector<glm::vec4> resample_elements(const ElementSet& old_set, const AtlasLayout& old_layout,
                                         const ElementSet& new_set, const AtlasLayout& new_layout,
                                         const std::vector<glm::vec4>& values, bool conserve) {
    std::vector<glm::vec4> out(new_set.elems.size(), glm::vec4(0, 0, 0, 1));
    for (size_t g = 0; g < new_set.tri_refs.size(); ++g) {
        const auto [m, t] = new_set.tri_refs[g];
        int og = old_set.global[m][t];
        if (og < 0) continue;
        const GpuTri& ot = old_set.tris[og];
        const auto& otile = old_layout.tiles[m][t];
        // The old tile's texels -> element values (one triangle per tile).
        const int s = otile.size;
        std::vector<int> at(size_t(s) * s, -1);
        glm::dvec3 sum_old(0.0);
        for (int i = 0; i < ot.info.y; ++i) {
            int e = ot.info.x + i;
            const auto& el = old_set.elems[e];
            int x = el.texel_xy().x - otile.x0, y = el.texel_xy().y - otile.y0;
            if (x >= 0 && y >= 0 && x < s && y < s) at[size_t(y) * s + x] = e;
            sum_old += glm::dvec3(values[e]) * double(el.area);
        }
        const GpuTri& nt = new_set.tris[g];
        glm::dvec3 sum_new(0.0);
        for (int i = 0; i < nt.info.y; ++i) {
            int e = nt.info.x + i;
            const auto& el = new_set.elems[e];
            const glm::vec2 uv = element_barycentrics(new_layout.tiles[m][t], el.texel_xy());
            const float u = uv.x, v = uv.y;
            glm::vec2 q = otile.q[0] * (1 - u - v) + otile.q[1] * u + otile.q[2] * v - glm::vec2(otile.x0, otile.y0) - 0.5f;
            int x0 = int(std::floor(q.x)), y0 = int(std::floor(q.y));
            glm::vec4 acc(0.0f);
            float wsum = 0.0f;
            for (int dy = 0; dy <= 1; ++dy)
                for (int dx = 0; dx <= 1; ++dx) {
                    int x = x0 + dx, y = y0 + dy;
                    if (x < 0 || y < 0 || x >= s || y >= s || at[size_t(y) * s + x] < 0) continue;
                    float w = (dx ? q.x - x0 : 1 - (q.x - x0)) * (dy ? q.y - y0 : 1 - (q.y - y0)) + 1e-6f;
                    acc += w * values[at[size_t(y) * s + x]];
                    wsum += w;
                }
            if (wsum <= 0.0f) {  // no old texel around: the nearest old element of the triangle
                float best = 1e30f;
                for (int k = 0; k < ot.info.y; ++k) {
                    const auto& oe = old_set.elems[ot.info.x + k];
                    float d = glm::length(element_barycentrics(otile, oe.texel_xy()) - glm::vec2(u, v));
                    if (d < best) best = d, acc = values[ot.info.x + k], wsum = 1.0f;
                }
            }
            out[e] = wsum > 0.0f ? acc / wsum : glm::vec4(0.0f);
            out[e].w = 1.0f;
            sum_new += glm::dvec3(out[e]) * double(el.area);
        }
        if (conserve)
            for (int c = 0; c < 3; ++c) {
                if (sum_new[c] <= 0.0) continue;
                float k = float(sum_old[c] / sum_new[c]);
                for (int i = 0; i < nt.info.y; ++i) out[nt.info.x + i][c] *= k;
            }
    }
    return out;
}

}  // namespace rb::gpu
