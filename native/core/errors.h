// Typed errors with context (DESIGN.md habit 5). The Python module maps them to
// ValueError, radbake_core.PhotometryError, radbake_core.MemoryLimitError and
// radbake_core.GpuError.
#pragma once

#include <stdexcept>
#include <string>

namespace rb {

// Bad user input (shapes, ranges, NaN). Message names the argument.
struct InputError : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

// A photometric file that cannot be read: file, 1-based line, what was expected.
struct PhotometryError : std::runtime_error {
    PhotometryError(const std::string& file, int line, const std::string& what)
        : std::runtime_error(file + ":" + std::to_string(line) + ": " + what),
          m_file(file), m_line(line) {}
    const std::string& file() const { return m_file; }
    int line() const { return m_line; }

private:
    std::string m_file;
    int m_line;
};

// A bake that would not fit in memory, refused before allocating (core/memory_estimate.h).
// Python: radbake_core.MemoryLimitError, a MemoryError.
struct MemoryLimitError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// An EGL or OpenGL failure: the call and the error code or log.
struct GpuError : std::runtime_error {
    GpuError(const std::string& call, const std::string& what)
        : std::runtime_error(call + ": " + what) {}
};

}  // namespace rb
