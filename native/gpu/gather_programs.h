// gather.comp's programs (see the head of shaders/gather.comp): one per pass and optional
// part, compiled on first use. On llvmpipe an invocation pays for code its program holds even
// where it never runs it, so each shot runs the smallest program that serves it.
#pragma once

#include <array>
#include <string>

#include "gpu/gl_handles.h"

namespace rb::gpu {

class GatherPrograms {
public:
    enum class Pass { Fine, Coarse };
    // Before any program: the disc term's regulariser, which every element program reads.
    void init(float far_regulariser) { m_far_regulariser = far_regulariser; }
    // An element shot's: over fine elements or coarse receivers, with a cluster shot's
    // sub-discs, or (fine only) the emitter probe's counting pass.
    const Program& element(Pass pass, bool sub_discs, bool probe);
    const Program& lights();  // lamp and sun shots

private:
    const Program& get(size_t slot, const std::string& defines);
    float m_far_regulariser = 1.0f;
    std::array<Program, 9> m_programs;  // 8 element variants, then the lights'
};

}  // namespace rb::gpu
