// Linked into the portable modules only (native/python/portable.cmake), which are built on
// Debian 12 (glibc 2.36) but must load on every Linux that blender.org's Blender runs on:
// glibc 2.28 and newer (RHEL/Rocky/Alma 8, Ubuntu 20.04, Debian 10).  What the module and
// its static libraries (libstdc++, OpenEXR, libepoxy, libpng) take from glibc is bound here
// to the oldest version that does the same job.  Every symbol below is local to the module
// (the version script), so no other library in Blender can bind to these definitions.
//
// Three kinds of symbols:
// - glibc 2.34 moved libpthread and libdl into libc and gave their functions a new version
//   (pthread_create@@GLIBC_2.34); the old GLIBC_2.2.5 versions are still exported by 2.34+
//   for old binaries and by libpthread.so.0 / libdl.so.2 before it.  The link wraps each
//   (-Wl,--wrap=NAME) and the wrapper calls NAME@GLIBC_2.2.5; the module lists
//   libpthread.so.0 and libdl.so.2 as needed, which 2.34+ keep as empty stubs.
// - Functions that got a new version with the same contract: log, exp, pow (2.29 dropped
//   their SVID error wrappers), stat and fstat64 (2.33 made them symbols; before they were
//   inline calls of __xstat / __fxstat64, which 2.33+ still export).
// - Functions an old glibc does not have: pthread_cond_clockwait (2.30, libstdc++'s
//   condition_variable waits on the steady clock) is a pthread_cond_timedwait with the
//   deadline moved to the realtime clock; __libc_single_threaded (2.32) is a local 0, which
//   only makes libstdc++ use atomic reference counts even in a single-threaded process;
//   arc4random (2.36, std::random_device, never drawn by RadBake) reads getrandom (2.25).
//
// .ci/make_wheel.py refuses a module that still needs a glibc newer than 2.28 or references
// a __wrap_ symbol this file does not define, so a symbol added by a new compiler or library
// fails the package build instead of a user's Blender.
#include <cmath>
#include <cstdint>
#include <ctime>
#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>
#include <sys/random.h>
#include <sys/stat.h>

extern "C" {

// One wrapper: __wrap_NAME forwards to NAME@VERSION.
#define RB_GLIBC_OLD(ret, name, params, args, version)                  \
    ret rb_old_##name params;                                           \
    __asm__(".symver rb_old_" #name "," #name "@" version);             \
    ret __wrap_##name params { return rb_old_##name args; }

RB_GLIBC_OLD(int, pthread_create, (pthread_t * t, const pthread_attr_t* a, void* (*f)(void*), void* arg),
             (t, a, f, arg), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_join, (pthread_t t, void** r), (t, r), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_detach, (pthread_t t), (t), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_once, (pthread_once_t * o, void (*f)(void)), (o, f), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_key_create, (pthread_key_t * k, void (*d)(void*)), (k, d), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_key_delete, (pthread_key_t k), (k), "GLIBC_2.2.5")
RB_GLIBC_OLD(void*, pthread_getspecific, (pthread_key_t k), (k), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_setspecific, (pthread_key_t k, const void* v), (k, v), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_rwlock_rdlock, (pthread_rwlock_t * l), (l), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_rwlock_wrlock, (pthread_rwlock_t * l), (l), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, pthread_rwlock_unlock, (pthread_rwlock_t * l), (l), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_init, (sem_t * s, int shared, unsigned v), (s, shared, v), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_destroy, (sem_t * s), (s), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_wait, (sem_t * s), (s), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_trywait, (sem_t * s), (s), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_post, (sem_t * s), (s), "GLIBC_2.2.5")
RB_GLIBC_OLD(int, sem_getvalue, (sem_t * s, int* v), (s, v), "GLIBC_2.2.5")
RB_GLIBC_OLD(void*, dlopen, (const char* f, int mode), (f, mode), "GLIBC_2.2.5")
RB_GLIBC_OLD(void*, dlsym, (void* h, const char* s), (h, s), "GLIBC_2.2.5")
RB_GLIBC_OLD(char*, dlerror, (void), (), "GLIBC_2.2.5")
RB_GLIBC_OLD(double, log, (double x), (x), "GLIBC_2.2.5")
RB_GLIBC_OLD(double, exp, (double x), (x), "GLIBC_2.2.5")
RB_GLIBC_OLD(double, pow, (double x, double y), (x, y), "GLIBC_2.2.5")

#undef RB_GLIBC_OLD

// What stat / fstat64 were before 2.33 (x86-64's _STAT_VER is 1).
int __xstat(int ver, const char* path, struct stat* buf);
int __fxstat64(int ver, int fd, struct stat64* buf);
int __wrap_stat(const char* path, struct stat* buf) { return __xstat(1, path, buf); }
int __wrap_fstat64(int fd, struct stat64* buf) { return __fxstat64(1, fd, buf); }

int __wrap_pthread_cond_clockwait(pthread_cond_t* c, pthread_mutex_t* m, clockid_t clock,
                                  const struct timespec* deadline) {
    if (clock == CLOCK_REALTIME) return pthread_cond_timedwait(c, m, deadline);
    timespec now{}, real{};
    clock_gettime(clock, &now);
    clock_gettime(CLOCK_REALTIME, &real);
    // The same time left, counted on the realtime clock (default condition variables wait on
    // it); a step of the wall clock during the wait lengthens or shortens it, as it did before
    // glibc 2.30.
    long long ns = (long long)(deadline->tv_sec - now.tv_sec) * 1000000000LL + (deadline->tv_nsec - now.tv_nsec) +
                   (long long)real.tv_sec * 1000000000LL + real.tv_nsec;
    if (ns < 0) ns = 0;
    timespec at{};
    at.tv_sec = time_t(ns / 1000000000LL);
    at.tv_nsec = long(ns % 1000000000LL);
    return pthread_cond_timedwait(c, m, &at);
}

char __libc_single_threaded = 0;

uint32_t arc4random(void) {
    uint32_t v = 0;
    while (getrandom(&v, sizeof v, 0) != static_cast<ssize_t>(sizeof v)) {
    }
    return v;
}

}  // extern "C"
