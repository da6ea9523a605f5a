// Returning freed heap memory to the system. glibc keeps freed memory below its heap top
// for reuse, so after a build's many small temporaries (per-triangle texel lists, coarse
// receivers) or a finished bake's engine are freed, the process would go on holding that
// peak: the next big allocation (an mmap) comes on top of it, and a Blender session that
// bakes many times keeps the highest (issue 10, memory).
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rb {

inline void return_free_memory() {
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

}  // namespace rb
