#include "core/settings.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace rb {
namespace {
bool is_pow2(int v) { return v > 0 && (v & (v - 1)) == 0; }
}  // namespace

void Settings::validate() const {
    if (!is_pow2(tile_size) || tile_size < 4 || tile_size > 1024)
        throw InputError("tile_size must be a power of two in [4, 1024], got " + std::to_string(tile_size));
    if (shoot_level < 0 || (tile_size >> shoot_level) < 1)
        throw InputError("shoot_level must be in [0, log2(tile_size)], got " + std::to_string(shoot_level));
    if (!is_pow2(max_page_size) || max_page_size < tile_size || max_page_size > 16384)
        throw InputError("max_page_size must be a power of two in [tile_size, 16384], got " +
                         std::to_string(max_page_size));
    if (max_iterations < 0) throw InputError("max_iterations must be >= 0");
    if (!(target_convergence >= 0.0 && target_convergence <= 1.0))
        throw InputError("target_convergence must be in [0, 1]");
    if (!std::isfinite(time_limit_s) || time_limit_s < 0.0)
        throw InputError("time_limit_s must be finite and >= 0 (None or 0: no limit), got " + std::to_string(time_limit_s));
    if (visibility_resolution < 16 || visibility_resolution > 8192)
        throw InputError("visibility_resolution must be in [16, 8192]");
    if (!(depth_tolerance >= 0.0 && depth_tolerance < 0.5))
        throw InputError("depth_tolerance must be in [0, 0.5)");
    if (!(disc_weight >= 0.0 && disc_weight <= 1.0)) throw InputError("disc_weight must be in [0, 1]");
    if (!(texels_per_metre >= 0.0) || !std::isfinite(texels_per_metre))
        throw InputError("texels_per_metre must be finite and >= 0 (0: uniform tiles)");
    if (!is_pow2(min_tile_size) || min_tile_size < 4 || !is_pow2(max_tile_size) || max_tile_size < min_tile_size ||
        max_tile_size > max_page_size)
        throw InputError("min_tile_size and max_tile_size must be powers of two, 4 <= min <= max <= max_page_size");
    if (subdivision_levels < 0 || subdivision_levels > 4) throw InputError("subdivision_levels must be in [0, 4]");
    if (refine_max_tile < 0) throw InputError("refine_max_tile must be 0 (no cap) or a tile edge in texels");
    if (!(subdivision_lower >= 0.0 && subdivision_lower <= subdivision_upper && subdivision_upper <= 1.0))
        throw InputError("subdivision thresholds must satisfy 0 <= lower <= upper <= 1");
    if (cluster_cells < 1 || cluster_cells > 4096) throw InputError("cluster_cells must be in [1, 4096], got " + std::to_string(cluster_cells));
    if (cluster_splits < 0 || cluster_splits > 8) throw InputError("cluster_splits must be in [0, 8], got " + std::to_string(cluster_splits));
    if (emitter_blocks < 0 || emitter_blocks > 65536)
        throw InputError("emitter_blocks must be in [0, 65536], got " + std::to_string(emitter_blocks));
    if (receiver_level < 1 || receiver_level > 4)
        throw InputError("receiver_level must be in [1, 4], got " + std::to_string(receiver_level));
    if (!(merge_tolerance >= 0.0 && merge_tolerance <= 1.0))
        throw InputError("merge_tolerance must be in [0, 1] (0: off), got " + std::to_string(merge_tolerance));
    if (reflected_resolution != 0 && (reflected_resolution < 16 || reflected_resolution > 8192))
        throw InputError("reflected_resolution must be 0 (half of visibility_resolution) or in [16, 8192], got " +
                         std::to_string(reflected_resolution));
    if (memory_limit_mb < 0)
        throw InputError("memory_limit_mb must be >= 0 (0: what the machine has available), got " +
                         std::to_string(memory_limit_mb));
    if (shot_cache_mb < 0 || shot_cache_mb > (1 << 20))
        throw InputError("shot_cache_mb must be in [0, 1048576] (0: off), got " + std::to_string(shot_cache_mb));
    if (dilation_passes < 0 || dilation_passes > 8) throw InputError("dilation_passes must be in [0, 8]");
}

int Settings::reflected_map_resolution() const {
    if (reflected_resolution > 0) return reflected_resolution;
    return std::max(std::min(64, visibility_resolution), visibility_resolution / 2);
}

}  // namespace rb
