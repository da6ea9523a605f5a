// Vectors to GPU buffers and back. Per-element buffers are read chunk by chunk, so that no
// read-back holds a whole copy beside the GPU's (on llvmpipe the GPU's is host memory too;
// issue 10, memory).
#pragma once

#include <algorithm>
#include <vector>

#include "gpu/gl_handles.h"

namespace rb::gpu {

constexpr size_t k_readback_chunk = size_t(1) << 16;

// A buffer holding v (make_buffer gives an empty one a word of storage).
template <class T>
Buffer upload_vector(const std::vector<T>& v, GLbitfield flags = GL_DYNAMIC_STORAGE_BIT) {
    return make_buffer(GLsizeiptr(v.size() * sizeof(T)), v.empty() ? nullptr : v.data(), flags);
}

template <class T>
std::vector<T> read_buffer(GLuint buf, size_t n) {
    std::vector<T> out(n);
    if (n) glGetNamedBufferSubData(buf, 0, GLsizeiptr(n * sizeof(T)), out.data());
    return out;
}

template <class T>
void read_range(GLuint buf, size_t first, size_t count, std::vector<T>& out) {
    out.resize(count);
    if (count) glGetNamedBufferSubData(buf, GLintptr(first * sizeof(T)), GLsizeiptr(count * sizeof(T)), out.data());
}

template <class F>
void for_chunks(size_t n, F f) {
    for (size_t first = 0; first < n; first += k_readback_chunk) f(first, std::min(k_readback_chunk, n - first));
}

// Element e of a buffer, for readers that go through it in increasing order: one chunk is
// held at a time.
template <class T>
class BufferWindow {
public:
    BufferWindow(GLuint buf, size_t n) : m_buf(buf), m_n(n) {}
    const T& operator()(size_t e) {
        if (e < m_first || e >= m_first + m_data.size()) {
            m_first = e;
            read_range(m_buf, e, std::min(k_readback_chunk, m_n - e), m_data);
        }
        return m_data[e - m_first];
    }

private:
    GLuint m_buf;
    size_t m_n, m_first = 0;
    std::vector<T> m_data;
};

}  // namespace rb::gpu
