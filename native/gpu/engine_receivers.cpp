// Receiver hierarchy (atlas/coarse_receivers.h, issue 10): a reflected-light shot gathers
// once per coarse receiver (2^k x 2^k texels), then its fine elements take that value
// unless their block is near the shooter. Direct light (lamps, and the element shots of
// emissive triangles) and every receiver within sqrt(k_near_coarse) block edges of a
// shooter keep full resolution.
#include <algorithm>

#include "atlas/coarse_receivers.h"
#include "core/errors.h"
#include "gpu/engine.h"
#include "gpu/shader_library.h"

namespace rb::gpu {
namespace {

// Squared distance, in coarse-receiver areas, below which a block's texels are evaluated
// one by one: within 4 block edges the form factor changes by more than ~1/4 across the
// block, so one value per block would show as steps (tests/python/test_receiver_hierarchy.py).
constexpr float k_near_coarse = 16.0f;

}  // namespace

void Engine::build_receiver_buffers() {
    m_coarse_count = 0;
    CoarseReceivers cr;
    if (m_use_hierarchy) cr = build_coarse_receivers(m_set, m_settings.receiver_level);
    m_coarse_count = cr.elems.size();
    auto sized = [](size_t n, size_t each, const void* data) {
        return make_buffer(GLsizeiptr(std::max<size_t>(n, 1) * each), n ? data : nullptr, GL_DYNAMIC_STORAGE_BIT);
    };
    m_coarse = sized(cr.elems.size(), sizeof(GpuElem), cr.elems.data());
    m_coarse_of = sized(cr.of.size(), sizeof(int), cr.of.data());
    m_coarse_ff = sized(cr.elems.size(), sizeof(float), nullptr);
    m_near_list = sized(cr.of.size() + 4, sizeof(int), nullptr);  // count, 3 pad, list
    m_near_args = sized(3, sizeof(GLuint), nullptr);
    m_stats.coarse_receivers = m_coarse_count;
    check_gl("upload coarse receivers");
}

// The gather program, its map and buffers are bound (gather_common). Element shots with the
// hierarchy: gather.comp over the coarse receivers, coarse_apply.comp over the fine elements
// (listing those near the shooter), gather.comp again over that list, dispatched from a
// count the GPU wrote (list_args.comp), so nothing is read back.
void Engine::gather_receivers(const ElementShot* shot) {
    if (!shot || !shot->coarse || m_coarse_count == 0) {
        set_uniform(m_gather, "u_coarse_pass", 0);
        dispatch_1d(m_set.elems.size(), 64);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        return;
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, m_coarse_of.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, m_near_list.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, m_near_args.id());
    set_uniform(m_gather, "u_near_coarse", k_near_coarse);
    set_uniform(m_gather, "u_coarse_pass", 1);
    set_uniform(m_gather, "u_elem_count", int(m_coarse_count));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_coarse.id());
    dispatch_1d(m_coarse_count, 64);
    set_uniform(m_gather, "u_coarse_pass", 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    const GLuint zero = 0;
    glClearNamedBufferSubData(m_near_list.id(), GL_R32UI, 0, sizeof zero, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);

    glUseProgram(m_coarse_apply.id());
    set_uniform(m_coarse_apply, "u_elem_count", int(m_set.elems.size()));
    set_uniform(m_coarse_apply, "u_deferred", shot->deferred ? 1 : 0);
    set_uniform(m_coarse_apply, "u_shooter_radiosity", shot->radiosity);
    dispatch_1d(m_set.elems.size(), 256);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(m_list_args.id());
    set_uniform(m_list_args, "u_local", 64);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);

    glUseProgram(m_gather.id());
    set_uniform(m_gather, "u_use_list", 1);
    set_uniform(m_gather, "u_elem_count", int(m_set.elems.size()));
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, m_near_args.id());
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    set_uniform(m_gather, "u_use_list", 0);
    m_stats.coarse_updates += double(m_coarse_count);
}

}  // namespace rb::gpu
