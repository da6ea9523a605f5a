#include "core/memory_estimate.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "atlas/elements.h"
#include "atlas/receiver_levels.h"
#include "core/errors.h"
#include "core/planner.h"

namespace rb {
namespace {

// Bytes per fine element in the solve (gpu/engine.cpp): the element, its unshot radiosity
// and its irradiance (RGBA float each), the shot's form factor and the list of receivers a
// shot can reach (engine_receivers.cpp).
constexpr double k_elem_device = sizeof(GpuElem) + 16 + 16 + 4 + 4;
// With the receiver hierarchy: coarse index and member list per fine element, and per
// coarse receiver its element, form factor, member range, place in the reached list, the
// light its triangle's blocks have summed (coarse_acc, a vec4) and its bounding radius.
constexpr double k_hier_fine_device = 4 + 4;
constexpr double k_coarse_device = sizeof(GpuElem) + 4 + 8 + 4 + 16 + 4;
// While they are built on the CPU, also each one's bounds and normal sum (coarse_receivers.cpp).
constexpr double k_coarse_build = 24 + 12 + 4;
// Per triangle on the GPU: GpuTri, its power and capture share, cluster membership, and
// its place in the maps' two draw lists (map_split.comp: 3 indices in each).
constexpr double k_tri_device = sizeof(GpuTri) + 16 + 4 + 8 + 24;
// Per triangle on the CPU: the element set's copy of the triangle, its references, tile,
// levels and cluster bookkeeping.
constexpr double k_tri_host = sizeof(GpuTri) + 96;
// The result per element: radiosity, irradiance (3 floats each) and texel (core/result.h).
constexpr double k_result_host = 28;
// The GL driver and the compiled shaders: llvmpipe's code pages, its JIT-compiled programs
// and context (~80 MB, bench_memory.py and heaptrack at 10 k-198 k triangles), and its
// rasteriser's bins for a visibility map of every triangle (~400 B per triangle at 50 k).
constexpr double k_fixed_software = 80.0 * (1 << 20);
constexpr double k_fixed_per_triangle_software = 400.0;
// The largest a driver that reports a smaller shader storage limit has been seen to honour:
// llvmpipe reports 128 MiB but bounds every access by the bound buffer's own size (the
// 198 k-triangle bench binds 192 MB of elements and matches the reference); past 2 GiB a
// 32-bit signed byte offset would wrap.
constexpr double k_software_buffer_cap = 2147483647.0;

double sq(int s) { return double(s) * double(s); }

}  // namespace

size_t elements_per_tile(int s) { return s < 3 ? 0 : size_t(s - 1) * size_t(s - 2) / 2; }

size_t coarse_receivers_per_tile(int s, int k) {
    // Blocks of 2^k texels that the tile's elements touch: m(m+1)/2 below the diagonal of
    // its m x m blocks, and for k >= 2 the m/2 that the outline's elements reach past it.
    const size_t m = size_t(std::max(s >> k, 1));
    if (m == 1) return elements_per_tile(s) > 0 ? 1 : 0;
    return m * (m + 1) / 2 + (k >= 2 ? m / 2 : 0);
}

MemoryEstimate estimate_memory(const Scene& scene, const Settings& settings, const AtlasLayout& layout) {
    MemoryEstimate est;
    double blocks = 0.0, pages = 0.0, largest_page = 0.0;
    for (const auto& tiles : layout.tiles)
        for (const auto& t : tiles) {
            if (t.page < 0) continue;
            ++est.triangles;
            est.elements += elements_per_tile(t.size);
            blocks += sq(std::max(t.size >> settings.shoot_level, 1));
        }
    const bool hierarchy = plans_receiver_hierarchy(settings, scene.triangle_count(), size_t(est.elements));
    if (hierarchy) {  // the engine's levels (atlas/receiver_levels.h)
        const std::vector<ReceiverTile> receivers = receiver_tiles(scene, layout);
        const std::vector<int> levels = receiver_levels(receivers, scene, settings);
        for (size_t i = 0; i < receivers.size(); ++i)
            est.coarse_receivers += coarse_receivers_per_tile(receivers[i].size, levels[i]);
    }
    for (const auto& p : layout.pages) {
        pages += sq(p.size);
        largest_page = std::max(largest_page, sq(p.size));
    }
    const double n = double(est.elements), c = double(est.coarse_receivers), t = double(est.triangles);
    const double cache_rows = blocks * n * 4.0;
    const double cache = cache_rows <= double(settings.shot_cache_mb) * (1 << 20) ? cache_rows : 0.0;
    double maps = sq(settings.visibility_resolution) * 5.0;  // depth + coverage
    if (settings.reflected_map_resolution() != settings.visibility_resolution)
        maps += sq(settings.reflected_map_resolution()) * 5.0;
    // The shadow-boundary detector: its depth and nearest-triangle maps, n_r and n_v per
    // triangle (gpu/subdivision.h).
    if (settings.subdivision_levels > 0) maps += sq(settings.visibility_resolution) * 8.0;
    // Lamp and sun maps also hold the nearest triangle per texel (4 bytes: the thin-wall ray
    // test, gather.comp ray_blocked).
    if (!scene.point_lights.empty() || !scene.spot_lights.empty() || !scene.luminaires.empty()) maps += sq(settings.visibility_resolution) * 4.0;
    if (!scene.directional_lights.empty() || scene.has_sky()) maps += sq(4096) * 9.0;  // the sun's map at most

    const double fine = n * (k_elem_device + (hierarchy ? k_hier_fine_device : 0.0));
    const double counts = settings.subdivision_levels > 0 ? t * 8.0 : 0.0;
    est.device_bytes = fine + c * k_coarse_device + t * k_tri_device + counts + maps + cache;
    est.largest_buffer_bytes = n * sizeof(GpuElem);
    // The CPU side at each step of the bake: the atlas raster (every page's texel owners)
    // while the elements stream out; the coarse receivers' arrays until uploaded; the result
    // with the post pass's page image and its numpy copy (RGBA float each).
    const double raster = pages * 4.0;
    const double coarse_build = hierarchy ? n * 8.0 + c * (k_coarse_device + k_coarse_build) : 0.0;
    const double post = n * k_result_host + largest_page * 32.0;
    const double tris = t * k_tri_host;
    est.host_bytes = tris + std::max({raster, coarse_build, post});
    est.fixed_bytes = k_fixed_software + t * k_fixed_per_triangle_software;
    return est;
}

namespace {

double read_number(const char* path) {
    std::ifstream f(path);
    double v = -1.0;
    if (!(f >> v)) return -1.0;  // missing, or "max" (cgroup v2: no limit)
    return v;
}

// What the process's memory cgroup still allows (a container's limit), -1 when unlimited.
double cgroup_headroom() {
    const char* pairs[2][2] = {{"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"},
                               {"/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                "/sys/fs/cgroup/memory/memory.usage_in_bytes"}};
    for (const auto& p : pairs) {
        const double limit = read_number(p[0]), used = read_number(p[1]);
        if (limit > 0.0 && limit < 1e18 && used >= 0.0) return std::max(limit - used, 0.0);
    }
    return -1.0;
}

}  // namespace

double available_host_bytes() {
    std::ifstream f("/proc/meminfo");
    std::string line;
    double avail = 0.0;
    while (std::getline(f, line))
        if (line.rfind("MemAvailable:", 0) == 0) {
            avail = std::atof(line.c_str() + 13) * 1024.0;  // "MemAvailable:  123456 kB"
            break;
        }
    const double room = cgroup_headroom();
    return room >= 0.0 && (avail <= 0.0 || room < avail) ? room : avail;
}

std::string format_bytes(double bytes) {
    char buf[32];
    if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
    else std::snprintf(buf, sizeof buf, "%.0f MB", std::max(bytes / 1e6, 1.0));
    return buf;
}

void check_memory(const MemoryEstimate& est, const MemoryLimits& limits, const Settings& settings,
                  const std::string& what) {
    const std::string fix =
        "; lower tile_size or texels_per_metre (halving the tile edge quarters the elements), "
        "subdivision_levels, or bake the scene in parts";
    std::ostringstream need;
    need << what << " needs about " << format_bytes(est.peak_bytes(limits.software)) << " ("
         << est.elements << " elements on " << est.triangles << " triangles: " << format_bytes(est.device_bytes)
         << " of solver buffers" << (limits.software ? "" : " on the GPU") << ", " << format_bytes(est.host_bytes)
         << " on the CPU, " << format_bytes(est.fixed_bytes) << " for the GL driver)";
    double limit = 0.0;
    std::string over;
    if (settings.memory_limit_mb > 0) {
        limit = double(settings.memory_limit_mb) * (1 << 20);
        over = "memory_limit_mb = " + std::to_string(settings.memory_limit_mb) + " (" + format_bytes(limit) + ")";
    } else if (double avail = available_host_bytes(); avail > 0.0) {
        limit = avail;
        over = "the " + format_bytes(limit) + " this machine has available (MemAvailable, or its container's limit)";
    }
    const double host_need = limits.software ? est.peak_bytes(true) : est.host_bytes + est.fixed_bytes;
    if (limit > 0.0 && host_need > limit) throw MemoryLimitError(need.str() + ", more than " + over + fix);
    if (!limits.software && limits.free_device_bytes > 0 && est.device_bytes > double(limits.free_device_bytes))
        throw MemoryLimitError(need.str() + ", more than the " + format_bytes(double(limits.free_device_bytes)) +
                               " the GPU has free" + fix);
    double block = double(limits.max_storage_block_bytes);
    if (limits.software) block = std::max(block, k_software_buffer_cap);
    if (block > 0.0 && est.largest_buffer_bytes > block)
        throw MemoryLimitError(what + " would bind " + format_bytes(est.largest_buffer_bytes) + " of elements (" +
                               std::to_string(est.elements) + " x " + std::to_string(sizeof(GpuElem)) +
                               " bytes) in one shader storage buffer, above this GPU's limit of " +
                               format_bytes(block) + " (GL_MAX_SHADER_STORAGE_BLOCK_SIZE)" + fix);
}

}  // namespace rb
