#include "gpu/gather_programs.h"

#include "gpu/shader_library.h"

namespace rb::gpu {

const Program& GatherPrograms::element(Pass pass, bool sub_discs, bool probe) {
    const bool coarse = pass == Pass::Coarse;
    std::string defines;
    if (coarse) defines += "#define COARSE_PASS 1\n";
    if (sub_discs) defines += "#define SUB_DISCS 1\n";
    if (probe && !coarse) defines += "#define EMITTER_PROBE 1\n";
    return get(size_t(coarse) | size_t(sub_discs) << 1 | size_t(probe && !coarse) << 2, defines);
}

const Program& GatherPrograms::lights() { return get(8, "#define LIGHT_SHOTS 1\n"); }

const Program& GatherPrograms::get(size_t slot, const std::string& defines) {
    Program& p = m_programs[slot];
    if (!p) {
        p = make_program({"gather.comp"}, defines);
        set_uniform(p, "u_far_regulariser", m_far_regulariser);
        set_uniform(p, "u_one", 1);  // gather.comp: loop bounds the compiler cannot unroll
    }
    return p;
}

}  // namespace rb::gpu
