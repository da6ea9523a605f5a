#include "gpu/phase_timers.h"

#include <cstring>

namespace rb::gpu {

PhaseTimers::PhaseTimers() {
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    m_software = r && (std::strstr(r, "llvmpipe") || std::strstr(r, "softpipe") || std::strstr(r, "swrast"));
}

void PhaseTimers::begin(Phase p) {
    if (m_open) end();
    m_phase = p;
    m_open = true;
    if (m_software) {
        m_start = std::chrono::steady_clock::now();
        return;
    }
    if (m_free.empty()) m_free.push_back(make_query());
    m_pending.emplace_back(std::move(m_free.back()), p);
    m_free.pop_back();
    glBeginQuery(GL_TIME_ELAPSED, m_pending.back().first.id());
}

void PhaseTimers::end() {
    if (!m_open) return;
    m_open = false;
    if (m_software) {
        glFinish();
        m_seconds[size_t(m_phase)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
        return;
    }
    glEndQuery(GL_TIME_ELAPSED);
}

void PhaseTimers::collect() {
    const size_t n = m_pending.size() - (m_open ? 1 : 0);
    for (size_t i = 0; i < n; ++i) {
        GLuint64 ns = 0;
        glGetQueryObjectui64v(m_pending[i].first.id(), GL_QUERY_RESULT, &ns);
        m_seconds[size_t(m_pending[i].second)] += double(ns) * 1e-9;
        m_free.push_back(std::move(m_pending[i].first));
    }
    m_pending.erase(m_pending.begin(), m_pending.begin() + std::ptrdiff_t(n));
}

std::map<std::string, double> PhaseTimers::seconds() const {
    static const char* names[] = {"map", "gather", "normalise", "select", "shooters", "post", "replay"};
    std::map<std::string, double> out;
    for (size_t i = 0; i < m_seconds.size(); ++i) out[names[i]] = m_seconds[i];
    return out;
}

}  // namespace rb::gpu
