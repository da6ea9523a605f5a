// The memory a bake will need, estimated from its atlas layout before anything is
// allocated (issue 14): a scene too large for the machine is refused in a second with a
// message naming the estimate, the limit and the setting to change, instead of growing
// for a minute and failing in a GL call or a bad_alloc (issue 10: a solve must not be lost
// to an allocation at its end).
//
// The counts come from the tile sizes, not from a guess: a tile of edge s holds at most
// (s-1)(s-2)/2 elements whatever the triangle's shape (the paper's rasterisation of a fixed
// tile polygon, section 3.1; texels whose clipped area is zero are dropped, ~3% in the box
// room), and its 2^k blocks are counted the same way (coarse_receivers_per_tile, within 10%);
// tests/python/test_memory_estimate.py checks both against the solver's own counts. The
// bytes per element are the solver's buffers (gpu/engine.cpp), the result (core/result.h)
// and the build's temporaries; the fixed part is the GL driver's and the compiled shaders'
// (measured on llvmpipe, tests/bench/bench_memory.py).
#pragma once

#include <cstddef>
#include <string>

#include "atlas/atlas_layout.h"
#include "core/scene.h"
#include "core/settings.h"

namespace rb {

struct MemoryEstimate {
    size_t triangles = 0, elements = 0, coarse_receivers = 0;
    double device_bytes = 0.0;       // solver buffers, maps, shot cache: GPU memory
    double host_bytes = 0.0;         // CPU side at its highest (atlas raster, result, post pass)
    double fixed_bytes = 0.0;        // GL driver and compiled shaders
    double largest_buffer_bytes = 0.0;  // one shader storage binding (the elements)
    // The process's growth at its peak: on a software device (llvmpipe) the GPU's buffers
    // are host memory as well.
    double peak_bytes(bool software) const {
        return (software ? device_bytes : 0.0) + host_bytes + fixed_bytes;
    }
};

// What the device lets the bake use (gpu/egl_context.h's GpuInfo, kept free of GL here).
struct MemoryLimits {
    bool software = true;
    long long free_device_bytes = 0;       // 0: not reported
    long long max_storage_block_bytes = 0; // GL_MAX_SHADER_STORAGE_BLOCK_SIZE; 0: not known
};

// Elements of one tile of edge s, and its coarse receivers at receiver level k.
size_t elements_per_tile(int s);
size_t coarse_receivers_per_tile(int s, int k);

MemoryEstimate estimate_memory(const Scene& scene, const Settings& settings, const AtlasLayout& layout);

// Linux's MemAvailable in bytes, or the memory cgroup's headroom where that is smaller (a
// container's limit); 0 where neither can be read.
double available_host_bytes();

// Throws MemoryLimitError (core/errors.h) when the estimate is above the limit
// (Settings::memory_limit_mb, or what the machine has available) or a buffer above what one
// shader may bind; `what` names the step ("this bake", "refining 120 triangles").
void check_memory(const MemoryEstimate& est, const MemoryLimits& limits, const Settings& settings,
                  const std::string& what);

// "1.2 GB", "340 MB", for messages and reports.
std::string format_bytes(double bytes);

}  // namespace rb
