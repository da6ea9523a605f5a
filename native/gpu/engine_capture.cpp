// Capture (issue 10, open scenes): the share of a surface's reflected light that lands on
// the scene, measured from the visibility map each reflected shot renders anyway (Nusselt's
// analogue: the cosine-weighted covered part of the hemisphere, shot_sum.comp). Selection
// weighs unshot power by it, so in a sun-lit open scene the ground and the roof, which
// reflect most of their light into the sky, no longer outrank the interior they barely
// light. Before a cluster's first shot its share comes from the rays of
// atlas/cluster_probe.h.
#include "gpu/buffer_io.h"
#include "gpu/engine.h"
#include "gpu/shader_library.h"

namespace rb::gpu {

void Engine::seed_capture() {
    if (!m_use_clusters || m_clusters.ranges.empty()) return;  // every capture stays 1
    std::vector<float> per_tri(m_set.tris.size(), 1.0f);
    for (size_t t = 0; t < per_tri.size(); ++t) per_tri[t] = m_cluster_capture[size_t(m_clusters.tri_cluster[t])];
    glNamedBufferSubData(m_capture.id(), 0, GLsizeiptr(per_tri.size() * sizeof(float)), per_tri.data());
    check_gl("capture prior");
}

void Engine::record_capture(int tri, int cluster, bool summed) {
    PhaseScope phase(m_timers, Phase::Normalise);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, m_shot_scale_buf.id());
    if (!summed) {
        // The map's coverage alone: shot_sum with no receivers sums only texels.
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, m_shot_ff.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, m_partials.id());
        const size_t groups = partial_count(0);
        glUseProgram(m_shot_sum.id());
        set_uniform(m_shot_sum, "u_elem_count", 0);
        set_uniform(m_shot_sum, "u_vis_res", m_visibility->resolution());
        set_uniform(m_shot_sum, "u_front", 1);
        glBindTextureUnit(1, m_visibility->front_texture());
        glDispatchCompute(GLuint(groups), 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        glUseProgram(m_shot_scale.id());
        set_uniform(m_shot_scale, "u_partials", int(groups));
        set_uniform(m_shot_scale, "u_shooter_area", 1.0f);
        glDispatchCompute(1, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    glUseProgram(m_capture_store.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, m_cluster_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 24, m_capture.id());
    set_uniform(m_capture_store, "u_tri", tri);
    set_uniform(m_capture_store, "u_cluster", cluster);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

}  // namespace rb::gpu
