// Time per solver phase (issue 10: "a per-phase time split from timers the engine keeps,
// no extra glFinish in normal runs"). On a hardware GPU: GL_TIME_ELAPSED queries around
// each phase, read back only where the loop already waits for the GPU (the selection
// read-back), so they never stall it. On a software device (llvmpipe) those queries are
// meaningless (measured: ~1100 s per 5 ms visibility map) and the draws run deferred, on
// the next command that reads their target; there the CPU is the device, so a glFinish at
// the end of a phase costs nothing but the wait the next phase would do anyway, and wall
// time is the phase's cost. Phases do not nest.
#pragma once

#include <array>
#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "gpu/gl_handles.h"

namespace rb::gpu {

enum class Phase { Map, Gather, Normalise, Select, Shooters, Post, Replay, Count };

class PhaseTimers {
public:
    PhaseTimers();  // needs the current GL context
    void begin(Phase p);
    void end();
    void collect();  // adds every finished query; call after a read-back that synced the GPU
    std::map<std::string, double> seconds() const;  // by phase name

private:
    std::vector<Query> m_free;
    std::vector<std::pair<Query, Phase>> m_pending;
    std::array<double, size_t(Phase::Count)> m_seconds{};
    bool m_open = false;
    bool m_software = false;
    Phase m_phase = Phase::Map;
    std::chrono::steady_clock::time_point m_start;
};

// Scoped phase: begin on construction, end on destruction.
class PhaseScope {
public:
    PhaseScope(PhaseTimers& t, Phase p) : m_t(t) { m_t.begin(p); }
    ~PhaseScope() { m_t.end(); }
    PhaseScope(const PhaseScope&) = delete;
    PhaseScope& operator=(const PhaseScope&) = delete;

private:
    PhaseTimers& m_t;
};

}  // namespace rb::gpu
