// Headless OpenGL 4.5 core context on the EGL device platform (EGL_EXT_platform_device).
// Prefers a hardware device, falls back to Mesa's software device (llvmpipe);
// RADBAKE_EGL_DEVICE=N picks device N. The context is current only on the thread that
// created it: the solver's worker thread (Blender's own context is never touched).
#pragma once

#include <string>

#include <epoxy/egl.h>

namespace rb::gpu {

struct GpuInfo {
    std::string vendor, renderer, version, device_extensions;
    int device_index = -1;
    int device_count = 0;
    bool software = false;
    // Limits the memory estimate checks before allocating (core/memory_estimate.h):
    // the largest buffer one shader may bind, and the device memory still free where the
    // driver says (GL_NVX_gpu_memory_info, GL_ATI_meminfo; 0 = not reported, as on
    // llvmpipe, whose buffers are host memory).
    long long max_storage_block_bytes = 0;
    long long free_device_bytes = 0;
};

class EglContext {
public:
    EglContext();  // creates and makes current on the calling thread; throws GpuError
    ~EglContext();
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    const GpuInfo& info() const { return m_info; }

private:
    EGLDisplay m_display = EGL_NO_DISPLAY;
    EGLContext m_context = EGL_NO_CONTEXT;
    GpuInfo m_info;
};

}  // namespace rb::gpu
