// Receiver hierarchy (atlas/coarse_receivers.h, issue 10): a reflected-light shot gathers
// once per coarse receiver (2^k x 2^k texels), then its fine elements take that value
// unless their block is near the shooter. Direct light (lamps, and the element shots of
// emissive triangles) and every receiver within sqrt(k_near_coarse) block edges of a
// shooter keep full resolution.
#include <algorithm>
#include <optional>

#include "atlas/coarse_receivers.h"
#include "atlas/receiver_levels.h"
#include "core/errors.h"
#include "gpu/engine.h"
#include "gpu/buffer_io.h"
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
    if (m_use_hierarchy) {
        BufferWindow<GpuElem> window(m_elems.id(), m_elem_count);  // the CPU copy is gone
        const std::vector<ReceiverTile> tiles = receiver_tiles(m_scene, m_layout);
        const std::vector<int> by_tile = receiver_levels(tiles, m_scene, m_settings);
        std::vector<int> levels(m_set.tris.size(), m_settings.receiver_level);  // by global triangle
        m_stats.receiver_levels.assign(5, 0);
        for (size_t i = 0; i < tiles.size(); ++i) {
            levels[size_t(m_set.global[size_t(tiles[i].mesh)][size_t(tiles[i].triangle)])] = by_tile[i];
            ++m_stats.receiver_levels[size_t(by_tile[i])];
        }
        cr = build_coarse_receivers(m_set, m_elem_count, levels,
                                    [&](size_t e) -> const GpuElem& { return window(e); });
    }
    m_coarse_count = cr.elems.size();
    const size_t fine = cr.of.size();
    {  // each triangle's coarse receivers are contiguous, in triangle order (build_coarse_receivers)
        std::vector<int> first(m_set.tris.size() + 1, int(m_coarse_count));
        for (size_t c = m_coarse_count; c-- > 0;) first[cr.elems[c].tri] = int(c);
        for (size_t t = m_set.tris.size(); t-- > 0;) first[t] = std::min(first[t], first[t + 1]);
        m_tri_coarse = upload_vector(first);
    }
    // Each array is freed once on the GPU, so the CPU copies never all coexist with theirs.
    auto upload_and_free = [](auto& v) {
        Buffer b = upload_vector(v);
        std::remove_reference_t<decltype(v)>().swap(v);
        return b;
    };
    m_coarse = upload_and_free(cr.elems);
    m_coarse_of = upload_and_free(cr.of);
    m_coarse_members = upload_and_free(cr.members);
    m_coarse_ranges = upload_and_free(cr.ranges);
    m_coarse_radius = upload_and_free(cr.radius);
    m_coarse_ff = make_buffer(GLsizeiptr(m_coarse_count * sizeof(float)), nullptr);
    // The near list of coarse shots, and the list of fine elements a per-texel shot can reach
    // (gather_fine_list): every element at most, with or without the hierarchy.
    m_near_list = make_buffer(GLsizeiptr((std::max(fine, m_elem_count) + 4) * sizeof(int)), nullptr);  // count, 3 pad, list
    m_near_args = make_buffer(GLsizeiptr(3 * sizeof(GLuint)), nullptr);
    m_coarse_list = make_buffer(GLsizeiptr((m_coarse_count + 4) * sizeof(int)), nullptr);  // the same layout
    m_coarse_acc = make_buffer(GLsizeiptr(std::max<size_t>(m_coarse_count, 1) * sizeof(glm::vec4)), nullptr);
    const float zero = 0.0f;
    glClearNamedBufferData(m_coarse_acc.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
    m_coarse_pending = false;
    m_stats.coarse_receivers = m_coarse_count;
    check_gl("upload coarse receivers");
}

// Runs `program` over the list at binding 17, from the count the GPU wrote there
// (list_args.comp writes the indirect dispatch arguments), so nothing is read back.
void Engine::dispatch_list(const Program& program, int local) {
    glUseProgram(m_list_args.id());
    set_uniform(m_list_args, "u_local", local);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    glUseProgram(program.id());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, m_near_args.id());
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

void Engine::clear_list(const Buffer& list) {
    const GLuint zero = 0;
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    glClearNamedBufferSubData(list.id(), GL_R32UI, 0, sizeof zero, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, list.id());
}

// One of receiver_cull.comp's programs into `list` (cleared first, bound at 17) over
// `invocations`; the caller has bound and set what that program reads beyond the shot.
void Engine::run_cull(const Program& cull, const Buffer& list, int skip_tri, const ElementShot& shot,
                      size_t invocations) {
    clear_list(list);
    glUseProgram(cull.id());
    set_uniform(cull, "u_skip_tri", skip_tri);
    set_shot_uniforms(cull, shot);
    dispatch_1d(invocations, 256);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// receiver_cull.comp into the list at binding 17 (cleared first): the `count` receivers
// bound as Elems (the fine elements, or the coarse receivers with their factors reset) that
// the shot can reach.
void Engine::list_reachable(int skip_tri, const ElementShot& shot, size_t count, bool fine,
                            const Buffer& list) {
    const Program& cull = m_receiver_culls[fine ? 0 : 1][shot.mask != 0 ? 1 : 0];
    set_uniform(cull, "u_elem_count", int(count));
    set_uniform(cull, "u_near_coarse", k_near_coarse);
    run_cull(cull, list, skip_tri, shot, count);
}

// The same list of fine elements for a shot with an emission profile (a spot's sphere, an
// area lamp's Spread), with the receiver hierarchy's blocks as a first step (receiver_cull.comp
// BY_COARSE): a block wholly behind the shooter's plane or outside the profile's cone lists
// none of its elements without reading them. The street's headlight spheres: each face's
// shot culled all 4.3 M elements to keep the ~1/10 in its 50-degree cone; the per-texel
// shots' culls were 43% of their time with the disc lamp's. Not for shots without a
// profile: there most blocks pass, and the court of bench_density.py with a 0.5 m quad
// lamp took 25.1 -> 28.5 s (the same 8 iterations), its list in block order.
void Engine::list_reachable_by_blocks(int skip_tri, const ElementShot& shot) {
    const Program& cull = m_receiver_cull_blocks;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, m_coarse_members.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, m_coarse_ranges.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, m_coarse.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 27, m_coarse_radius.id());
    set_uniform(cull, "u_coarse_count", int(m_coarse_count));
    run_cull(cull, m_near_list, skip_tri, shot, m_coarse_count);
}

// An emissive triangle's blocks share their list where nothing but their planes and the
// receivers' horizons drop receivers (no emission profile: its cone or Spread is read from
// each block's own centre). The street's disc lamp shoots 3 blocks per triangle at Fast and
// 10 at Balanced, and each block's cull walked all 4.3 M elements to drop almost nothing:
// its 24 triangles' shots 29.0-32.4 -> 25.4-25.6 s at Fast.
void Engine::share_block_list(int tri, const std::vector<LevelledShooter>& blocks) {
    m_share_list = false;
    m_list_shared = false;
    const TriangleRef ref = m_set.tri_refs[tri];
    const Mesh& mesh = m_scene.meshes[size_t(ref.mesh)];
    if (blocks.size() < 2 || !emits(mesh.emission[ref.triangle]) || mesh.spot_masked || mesh.spread_masked()) return;
    std::vector<glm::vec4> planes;
    planes.reserve(2 * blocks.size());
    for (const auto& b : blocks) {
        planes.push_back(b.s.pos_area);
        planes.push_back(b.s.normal);
    }
    m_block_planes = upload_vector(planes);
    m_block_planes_count = blocks.size();
    m_share_list = true;
}

void Engine::list_reachable_any(int skip_tri, const ElementShot& shot) {
    const Program& cull = m_receiver_cull_any;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 28, m_block_planes.id());
    set_uniform(cull, "u_blocks", int(m_block_planes_count));
    set_uniform(cull, "u_elem_count", int(m_elem_count));
    run_cull(cull, m_near_list, skip_tri, shot, m_elem_count);
}

// A per-texel element shot (direct light from emissive triangles, every shot without the
// hierarchy) over the fine elements it can reach: receiver_cull.comp lists them, dropping
// only those gather.comp would give a zero form factor (behind the shooter, below their
// horizon), and gather.comp runs over the list. A software rasteriser runs every instruction
// of the gather for every lane, so the half of a room behind an emissive triangle cost a full
// gather each: 209 k-triangle room, 4.4 M elements, one shot of a sphere lamp's triangle 1.0 -> 0.31 s;
// where little is behind the shooter (a wall of a bare room) it costs about what it saves.
void Engine::gather_fine_list(int skip_tri, const ElementShot& shot) {
    const Program& gather = gather_program(&shot);
    if (shot.deferred) {
        // The gather writes shot_ff only for the listed elements; shot_apply.comp reads all.
        const float zero = 0.0f;
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
        glClearNamedBufferData(m_shot_ff.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, m_near_args.id());
    if (m_share_list && m_list_shared) {
        // The triangle's list, made for its first block (share_block_list).
    } else if (m_share_list) {
        list_reachable_any(skip_tri, shot);
        m_list_shared = true;
    } else if (m_coarse_count > 0 && shot.mask != 0) {
        list_reachable_by_blocks(skip_tri, shot);
    } else {
        list_reachable(skip_tri, shot, m_elem_count, true, m_near_list);
    }
    glUseProgram(gather.id());
    set_uniform(gather, "u_use_list", 1);
    dispatch_list(gather, 64);
    set_uniform(gather, "u_use_list", 0);
}

// The gather program, its map and buffers are bound (gather_common). Element shots with the
// hierarchy: receiver_cull.comp lists the coarse receivers the shot can reach, gather.comp
// runs over that list (adding each one's light to coarse_acc unless the shot is deferred),
// coarse_near.comp lists the fine elements of those near the shooter, and gather.comp runs
// again over that second list. The fine elements take coarse_acc in flush_coarse; a deferred
// shot's coarse values go into it in normalise_and_apply (scaled).
void Engine::gather_receivers(int skip_tri, const ElementShot* shot) {
    m_last_shot_coarse = false;
    if (shot && (!shot->coarse || m_coarse_count == 0)) {
        gather_fine_list(skip_tri, *shot);
        return;
    }
    if (!shot) {  // a lamp or the sun: every element
        dispatch_1d(m_elem_count, 64);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        return;
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, m_coarse_ff.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, m_coarse_of.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, m_near_args.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_coarse.id());

    // Its own list: apply_listed reads it again after the near list is made.
    list_reachable(skip_tri, *shot, m_coarse_count, false, m_coarse_list);

    const Program& coarse = gather_program(shot, true);
    set_uniform(coarse, "u_accumulate", shot->deferred ? 0 : 1);
    dispatch_list(coarse, 64);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    m_stats.coarse_updates += double(m_coarse_count);

    // The near blocks' elements from the coarse receivers alone. coarse_apply.comp listed
    // them and applied the coarse values in one pass over every fine element, for every
    // block: the street's reflected blocks each walked all of its 4.3 M elements, most of
    // which they had not reached.
    clear_list(m_near_list);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, m_coarse_members.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, m_coarse_ranges.id());
    glUseProgram(m_coarse_near.id());
    set_uniform(m_coarse_near, "u_coarse_count", int(m_coarse_count));
    dispatch_1d(m_coarse_count, 256);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    const Program& fine = gather_program(shot);
    set_uniform(fine, "u_use_list", 1);
    dispatch_list(fine, 64);  // deferred: stores shot_ff; else applies as it gathers
    set_uniform(fine, "u_use_list", 0);
    glUseProgram(fine.id());
    if (shot->deferred) {  // normalise_and_apply sums the factors, then applies both lists (apply_listed)
        m_last_shot_coarse = true;
        return;
    }
    m_coarse_pending = true;  // flush_coarse hands it on where it is read
}

// coarse_flush.comp: every coarse receiver holding light gives it to its fine elements and
// is cleared. One pass over the coarse receivers for all the shots since the last, where a
// pass over every fine element per block was (issue 10: the court of bench_density.py at
// 24 texels/m, 5.9 of its 13.6 s of gathers to 97%), then one over the reached blocks'
// elements per shot (the 198 k-triangle room: 19 ms a shot, its selections come every ~6).
void Engine::flush_coarse(bool timed) {
    if (!m_coarse_pending) return;
    m_coarse_pending = false;
    // Not inside another phase: a scope of its own would end that one early, and on a
    // software rasteriser add a glFinish.
    std::optional<PhaseScope> phase;
    if (timed) phase.emplace(m_timers, Phase::Normalise);
    bind_flush_buffers();
    glUseProgram(m_coarse_flush.id());
    set_uniform(m_coarse_flush, "u_coarse_count", int(m_coarse_count));
    dispatch_1d(m_coarse_count, 64);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// What coarse_flush.comp reads and writes in both its forms.
void Engine::bind_flush_buffers() {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, m_elems.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, m_coarse_acc.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, m_residual.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m_irradiance.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, m_coarse_members.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, m_coarse_ranges.id());
}

// Before a shooter reads its elements' residuals: the light its own coarse receivers hold
// (the rest stays pending). Inside the caller's phase.
void Engine::flush_coarse_of(int tri, int cluster) {
    if (!m_coarse_pending) return;
    const int count = cluster >= 0 ? m_clusters.ranges[size_t(cluster)].y : 1;
    bind_flush_buffers();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, m_tri_coarse.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, m_cluster_tris.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, m_cluster_ranges.id());
    glUseProgram(m_coarse_flush_tris.id());
    set_uniform(m_coarse_flush_tris, "u_cluster", cluster);
    set_uniform(m_coarse_flush_tris, "u_tri", tri);
    set_uniform(m_coarse_flush_tris, "u_count", count);
    dispatch_1d(size_t(count), 64);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

}  // namespace rb::gpu
