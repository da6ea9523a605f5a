// Linked into the portable modules only (native/python/portable.cmake).  The static
// libstdc++ of GCC 12 on glibc 2.36 refers to arc4random (std::random_device, pulled in
// through the copy-on-write string instantiations), which would make the module demand
// glibc 2.36 although RadBake never draws a random device number.  This local definition
// satisfies that reference with getrandom (glibc 2.25), so the module's newest glibc symbol
// is 2.34.  The version script keeps it local: no other library in Blender can bind to it.
#include <cstdint>
#include <sys/random.h>

extern "C" uint32_t arc4random(void) {
  uint32_t v = 0;
  while (getrandom(&v, sizeof v, 0) != static_cast<ssize_t>(sizeof v)) {
  }
  return v;
}
