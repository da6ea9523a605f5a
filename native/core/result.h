// What a bake produces: per-element radiosity and irradiance (linear), the per-triangle
// tiles that map mesh triangles into atlas pages, and statistics.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"
#include "core/region_error.h"

namespace rb {

struct EffectDecision {
    std::string name;
    bool on = false;
    std::string reason;
};

struct Stats {
    int iterations = 0;            // shooters shot (triangles and lights)
    size_t triangles = 0, skipped_triangles = 0, elements = 0;
    // The lightmap's texel edge over the scene, metres (atlas/texel_sizes.h), as laid out
    // before any refinement at shadow boundaries.
    double texel_min_m = 0.0, texel_median_m = 0.0, texel_max_m = 0.0;
    size_t shooter_elements = 0;   // element shots (visibility maps rendered)
    double element_updates = 0.0;  // receiver evaluations, for throughput
    double shot_fraction = 0.0;    // 1 - unshot / emitted (convergence)
    std::string stop_reason;
    double setup_s = 0.0, solve_s = 0.0, post_s = 0.0;
    double subdivision_s = 0.0;    // part of solve_s spent detecting and refining (paper Table 1)
    size_t refined_triangles = 0;  // triangles whose tile was refined at shadow boundaries
    size_t refine_capped = 0;  // at a shadow boundary, but their tile is at Settings::refine_max_tile
    size_t penumbra_resolved = 0;  // at an area light's shadow boundary, but its penumbra already
                                   // spans texels (ShadowBoundaryDetector::k_resolved_penumbra): not refined
    int max_level = 0;
    size_t clusters = 0;           // shooter clusters (0: off)
    size_t cluster_shots = 0;      // iterations that shot a whole cluster
    size_t buried_cluster_points = 0;  // cluster shots moved off a point inside an object
    size_t readbacks = 0;  // waits for the GPU to read results back while solving (issue 10)
    size_t selections = 0;  // shooter reductions (batched selection: fewer than the iterations)
    size_t cluster_splits = 0;     // clusters split near the surfaces they light
    size_t cluster_runs = 0;       // runs of consecutive elements the clusters hold (Engine::upload_cluster_ranges)
    size_t coarse_receivers = 0;   // receiver hierarchy blocks (0: off)
    bool subgroup_lists = false;   // receiver lists compacted by subgroup ballots (receiver_cull.comp)
    std::vector<size_t> receiver_levels;  // triangles per coarse level 0..4 (empty: off)
    size_t emitter_probes = 0;     // emissive triangles probed for shadows (emitter blocks)
    size_t replayed_shots = 0;     // element shots replayed from stored form-factor rows (shot cache)
    size_t shot_cache_rows = 0, shot_cache_bytes = 0;  // rows stored at most, and their bytes
    size_t coarse_reshots = 0;     // triangle shots made one level coarser (Settings::coarse_reshots)
    int sun_map_resolution = 0;    // edge of the parallel lights' orthographic map (0: none)
    double coarse_updates = 0.0;   // coarse receivers gathered (beside element_updates)
    std::map<std::string, double> phase_s;  // GPU seconds per solver phase (map, gather, ...)
    double emitted_power = 0.0;    // luminance-weighted W (or lm): the emitters' power
    double unshot_power = 0.0, absorbed_power = 0.0, arrived_power = 0.0;
    glm::dvec3 ambient{0.0};       // eq. 4 ambient radiosity at the end (W/m²), if displayed
    // What a user can act on: the radiosity still to arrive, relative to the mean baked
    // radiosity of the surfaces that do not emit (of all where every surface emits; a lamp
    // mesh's own radiosity is not what its lightmap misses). The ambient term's closed-scene
    // estimate (eqs. 4-6: ρ̄ · R · unshot / total area) scaled by `capture`, the share of the
    // surfaces' shot power that reached surfaces so far (1 in a closed room, ~0 for a lone
    // plane under the sky), R = 1/(1 - ρ̄ capture).
    double estimated_error = 0.0;
    // The same, region by region (core/region_error.h): per shooter cluster, and the worst
    // that clusters holding 2% of the lit area reach (0 without clusters).
    std::vector<RegionError> regions;
    double region_error = 0.0;
    // Settings::region_check: (shot fraction, region error) at each check, and the target
    // it raised the shot fraction to (the settings' where it never did).
    std::vector<std::pair<double, double>> region_checks;
    double shot_target = 0.0;
    double capture = 1.0;
    double mean_radiosity = 0.0;   // area-weighted luminance, W/m²
    std::string units = "radiometric";
    // core/memory_estimate.h: the estimated peak growth of the process (refinement included)
    // and the GPU buffers' share; why refinement stopped early, empty if it did not.
    double memory_estimate_bytes = 0.0, memory_estimate_device_bytes = 0.0;
    std::string refinement_stopped;
    std::map<std::string, std::string> gpu;
    std::vector<EffectDecision> effects;
    // What the input lost on its way in, per mesh, in words (skipped triangles and why,
    // reflectance clamped to 1); empty when nothing was.
    std::vector<std::string> warnings;
};

struct ResultPage {
    int mesh = 0;
    int size = 0;
    size_t first = 0, count = 0;  // its elements: [first, first + count) of Result's arrays
};

// The solve's answer is per element (one per occupied texel, paper 3); a page image is a
// view of it, made on demand (result_pages.cpp). Holding the pages instead would cost 32
// bytes per page texel (radiosity and irradiance RGBA float), and a page has 3-5 texels per
// element (tile gutters, packing): more than the solve itself (issue 10, memory).
struct Result {
    std::vector<ResultPage> pages;
    AtlasLayout layout;
    // Per element, in page order: the displayed radiosity and irradiance (the ambient term,
    // eqs. 4-6, added when it is on) and the element's page texel (x | y << 16).
    std::vector<glm::vec3> radiosity, irradiance;
    std::vector<uint32_t> texels;
    int dilation_passes = 2;
    Stats stats;
    // core/result_edges.h: per mesh, per triangle, per edge, the triangle across it where
    // the surface is smooth (3 * triangle + its edge), else -1.
    std::vector<std::vector<glm::ivec3>> smooth_edges;

    // One page, size² RGBA (alpha 1 where a value is shown), row 0 = v 0: element values
    // scattered to their texels, then the display-only dilation (paper 3.1).
    std::vector<float> page_image(int page, bool irradiance) const;

    // Bilinear sample of the display pages (dilated) at points on mesh triangles, as a
    // renderer with GL_LINEAR filtering would see them. Skipped triangles give zero.
    // seamless: within one texel of a smooth edge (smooth_edges) the value is blended with the
    // neighbour's at the nearest edge point, half and half on the edge, so that a lightmap
    // made from these samples is continuous across triangle edges (issue 13).
    std::vector<glm::vec3> sample(int mesh, const std::vector<int>& triangles,
                                  const std::vector<glm::vec2>& barycentrics, bool irradiance,
                                  bool seamless = false) const;
};

}  // namespace rb
