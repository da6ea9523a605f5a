// Output files are written under a temporary name beside the final one and renamed into
// place only once complete and closed: a full disk or a failed write leaves the previous
// good file, never a truncated one (rename within one folder is atomic on POSIX).
#pragma once

#include <string>

namespace rb {

class AtomicFile {
public:
    explicit AtomicFile(const std::string& path);  // InputError for a path with a NUL byte
    ~AtomicFile();                                 // removes the temporary unless committed
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& temp_path() const { return m_temp; }
    void commit();  // renames the temporary to the final path (InputError with the reason)

private:
    std::string m_path, m_temp;
    bool m_committed = false;
};

// InputError when a path holds a NUL byte: the C library would cut it there and write or
// read another file than the one named.
void check_path(const std::string& path, const char* what);

}  // namespace rb
