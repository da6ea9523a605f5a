#include "gpu/subdivision.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

#include "core/errors.h"
#include "gpu/shader_library.h"

namespace rb::gpu {

ShadowBoundaryDetector::ShadowBoundaryDetector(int resolution)
    : m_resolution(resolution),
      m_program(make_program({"visibility.vert", "visibility.tesc", "visibility.tese", "visibility.frag"})),
      m_depth(make_texture_2d(GL_DEPTH_COMPONENT32F, resolution, resolution)),
      m_fbo(make_framebuffer()),
      m_vao(make_vertex_array()) {
    glNamedFramebufferTexture(m_fbo.id(), GL_DEPTH_ATTACHMENT, m_depth.id(), 0);
    glNamedFramebufferDrawBuffer(m_fbo.id(), GL_NONE);
    if (glCheckNamedFramebufferStatus(m_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GpuError("glCheckNamedFramebufferStatus(shadow boundary map)", "incomplete framebuffer");
}

std::vector<float> ShadowBoundaryDetector::visible_ratio(const VisibilityView& view, GLuint tri_buffer,
                                                         int tri_count, const OccluderRuns& occluders,
                                                         int min_fragments) {
    while (int(m_queries.size()) < 2 * tri_count) m_queries.push_back(make_query());
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo.id());
    glViewport(0, 0, m_resolution, m_resolution);
    bind_visibility_program(m_program, m_vao, view, m_resolution, tri_buffer);
    glEnable(GL_DEPTH_CLAMP);
    glEnable(GL_CLIP_DISTANCE0);
    glDisable(GL_CULL_FACE);
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    // Step 1: no depth test, every fragment of every triangle (independent of order).
    glDisable(GL_DEPTH_TEST);
    for (int t = 0; t < tri_count; ++t) {
        glBeginQuery(GL_SAMPLES_PASSED, m_queries[2 * t].id());
        glDrawArrays(GL_PATCHES, 3 * t, 3);
        glEndQuery(GL_SAMPLES_PASSED);
    }
    // Step 2: depth pre-pass.
    glEnable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    occluders.draw();
    // Step 3: LEQUAL, the visible fragments.
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    for (int t = 0; t < tri_count; ++t) {
        glBeginQuery(GL_SAMPLES_PASSED, m_queries[2 * t + 1].id());
        glDrawArrays(GL_PATCHES, 3 * t, 3);
        glEndQuery(GL_SAMPLES_PASSED);
    }
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CLIP_DISTANCE0);
    glDisable(GL_DEPTH_CLAMP);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    std::vector<float> ratio(tri_count, -1.0f);
    for (int t = 0; t < tri_count; ++t) {
        GLuint nr = 0, nv = 0;
        glGetQueryObjectuiv(m_queries[2 * t].id(), GL_QUERY_RESULT, &nr);
        glGetQueryObjectuiv(m_queries[2 * t + 1].id(), GL_QUERY_RESULT, &nv);
        if (int(nr) >= min_fragments) ratio[t] = float(nv) / float(nr);
    }
    check_gl("shadow boundary detection");
    return ratio;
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
            sum_old += glm::dvec3(values[e]) * double(el.pos_area.w);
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
            sum_new += glm::dvec3(out[e]) * double(el.pos_area.w);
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
