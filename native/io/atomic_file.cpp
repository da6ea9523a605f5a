#include "io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#include "core/errors.h"

namespace rb {

void check_path(const std::string& path, const char* what) {
    if (path.find('\0') != std::string::npos)
        throw InputError(std::string(what) + " contains a NUL byte");
    if (path.empty()) throw InputError(std::string(what) + " is empty");
}

AtomicFile::AtomicFile(const std::string& path) : m_path(path) {
    check_path(path, "path");
    static std::atomic<unsigned> counter{0};
    m_temp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

AtomicFile::~AtomicFile() {
    if (!m_committed) std::remove(m_temp.c_str());
}

void AtomicFile::commit() {
    if (std::rename(m_temp.c_str(), m_path.c_str()) != 0)
        throw InputError("cannot move the finished file into place as " + m_path + ": " + std::strerror(errno));
    m_committed = true;
}

}  // namespace rb
