#include "gpu/egl_context.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

#include <epoxy/gl.h>

#include "core/errors.h"

namespace rb::gpu {
namespace {

std::string egl_error_name(EGLint e) {
    switch (e) {
        case EGL_SUCCESS: return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
        case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
        case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
        case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
        default: return "EGL error 0x" + std::to_string(e);
    }
}

[[noreturn]] void fail(const std::string& call) {
    throw GpuError(call, egl_error_name(eglGetError()));
}

// Free device memory where the driver reports it, in bytes (0: unknown).
long long free_device_memory() {
    GLint kb[4] = {0, 0, 0, 0};
    if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) {
        glGetIntegerv(GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX, kb);
    } else if (epoxy_has_gl_extension("GL_ATI_meminfo")) {
        glGetIntegerv(GL_VBO_FREE_MEMORY_ATI, kb);  // [0]: total free in the pool, KiB
    }
    while (glGetError() != GL_NO_ERROR) {
    }
    return 1024LL * std::max(kb[0], 0);
}

void query_limits(GpuInfo& info) {
    GLint64 block = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &block);
    info.max_storage_block_bytes = block;
    info.free_device_bytes = free_device_memory();
}

bool is_software(const char* exts) {
    return exts && std::strstr(exts, "EGL_MESA_device_software") != nullptr;
}

// Hardware devices first (in enumeration order), then software ones.
int choose_device(const std::vector<EGLDeviceEXT>& devices) {
    if (const char* env = std::getenv("RADBAKE_EGL_DEVICE")) {
        char* end = nullptr;
        long n = std::strtol(env, &end, 10);
        if (end == env || *end != '\0' || n < 0 || n >= static_cast<long>(devices.size()))
            throw GpuError("RADBAKE_EGL_DEVICE", std::string("'") + env + "' is not a device index in [0, " +
                                                     std::to_string(devices.size()) + ")");
        return static_cast<int>(n);
    }
    for (size_t i = 0; i < devices.size(); ++i)
        if (!is_software(eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS))) return static_cast<int>(i);
    return 0;
}

// The process that first initialised EGL. The GL driver's threads and its display state do
// not survive fork(): a forked child's first context waited forever (issue 14; Python's
// multiprocessing forks by default on Linux). Checked before any EGL call.
std::atomic<pid_t> g_egl_pid{0};

void refuse_forked_child() {
    const pid_t self = getpid();
    pid_t first = 0;
    if (g_egl_pid.compare_exchange_strong(first, self) || first == self) return;
    throw GpuError("EGL context", "this process was forked (fork(), or multiprocessing's default 'fork' start "
                                  "method) from process " + std::to_string(first) +
                                  ", which had already used the GPU; the GL driver does not survive fork, "
                                  "and a context here would wait forever. Start the worker processes with "
                                  "multiprocessing.get_context('spawn') (or 'forkserver'), or fork before "
                                  "the parent uses radbake_core");
}

}  // namespace

EglContext::EglContext() {
    refuse_forked_child();
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") &&
        !epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_base"))
        throw GpuError("eglQueryDevicesEXT", "EGL_EXT_device_enumeration is not available");
    EGLint count = 0;
    if (!eglQueryDevicesEXT(0, nullptr, &count)) fail("eglQueryDevicesEXT");
    if (count <= 0) throw GpuError("eglQueryDevicesEXT", "no EGL device found (is Mesa's libegl-mesa0 installed?)");
    std::vector<EGLDeviceEXT> devices(count);
    if (!eglQueryDevicesEXT(count, devices.data(), &count)) fail("eglQueryDevicesEXT");
    int index = choose_device(devices);

    m_display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[index], nullptr);
    if (m_display == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(m_display, &major, &minor)) fail("eglInitialize");
    if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI");
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    // Surfaceless: all rendering goes to framebuffer objects (EGL_KHR_no_config_context).
    m_context = eglCreateContext(m_display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (m_context == EGL_NO_CONTEXT) {
        fail("eglCreateContext(OpenGL 4.5 core)");
    }
    if (!eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context)) {
        eglDestroyContext(m_display, m_context);
        fail("eglMakeCurrent");
    }
    const char* exts = eglQueryDeviceStringEXT(devices[index], EGL_EXTENSIONS);
    m_info.vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
    m_info.renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    m_info.version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    m_info.device_extensions = exts ? exts : "";
    m_info.device_index = index;
    m_info.device_count = count;
    m_info.software = is_software(exts);
    query_limits(m_info);
}

EglContext::~EglContext() {
    eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    // No eglTerminate: the display is shared by every context on this device in the
    // process (EGL displays are per device), and terminating it would kill other solvers.
    eglDestroyContext(m_display, m_context);
}

}  // namespace rb::gpu
