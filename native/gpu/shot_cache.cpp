#include "gpu/shot_cache.h"

#include <algorithm>



namespace rb::gpu {

void ShotCache::reset(size_t elements, size_t budget_bytes) {
    m_rows.clear();
    m_row_bytes = std::max<size_t>(elements, 1) * sizeof(float);
    m_capacity = elements > 0 ? budget_bytes / m_row_bytes : 0;
}

uint64_t ShotCache::key(int tri, int level, int corner_x, int corner_y) {
    // Page texel corners are below 2^16 (max_page_size <= 2^14); levels below 2^4.
    return (uint64_t(uint32_t(tri)) << 36) | (uint64_t(level & 0xf) << 32) | (uint64_t(corner_x & 0xffff) << 16) |
           uint64_t(corner_y & 0xffff);
}

GLuint ShotCache::find(uint64_t key) const {
    auto it = m_rows.find(key);
    return it == m_rows.end() ? 0 : it->second.id();
}

GLuint ShotCache::store(uint64_t key) {
    if (m_rows.size() >= m_capacity) return 0;
    Buffer b = make_buffer(GLsizeiptr(m_row_bytes), nullptr);
    check_gl("shot cache row");
    const GLuint id = b.id();
    m_rows[key] = std::move(b);
    return id;
}

}  // namespace rb::gpu
