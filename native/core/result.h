// What a bake produces: atlas pages (radiosity and irradiance, float RGBA, linear), the
// per-triangle tiles that map mesh triangles into them, and statistics.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"

namespace rb {

struct EffectDecision {
    std::string name;
    bool on = false;
    std::string reason;
};

struct Stats {
    int iterations = 0;            // shooters shot (triangles and lights)
    size_t triangles = 0, skipped_triangles = 0, elements = 0;
    size_t shooter_elements = 0;   // element shots (visibility maps rendered)
    double element_updates = 0.0;  // receiver evaluations, for throughput
    double shot_fraction = 0.0;    // 1 - unshot / emitted (convergence)
    std::string stop_reason;
    double setup_s = 0.0, solve_s = 0.0, post_s = 0.0;
    double subdivision_s = 0.0;    // part of solve_s spent detecting and refining (paper Table 1)
    size_t refined_triangles = 0;  // triangles whose tile was refined at shadow boundaries
    int max_level = 0;
    size_t clusters = 0;           // shooter clusters (0: off)
    size_t cluster_shots = 0;      // iterations that shot a whole cluster
    size_t coarse_receivers = 0;   // receiver hierarchy blocks (0: off)
    size_t emitter_probes = 0;     // emissive triangles probed for shadows (emitter blocks)
    double coarse_updates = 0.0;   // coarse receivers gathered (beside element_updates)
    std::map<std::string, double> phase_s;  // GPU seconds per solver phase (map, gather, ...)
    double emitted_power = 0.0;    // luminance-weighted W (or lm): the emitters' power
    double unshot_power = 0.0, absorbed_power = 0.0, arrived_power = 0.0;
    glm::dvec3 ambient{0.0};       // eq. 4 ambient radiosity at the end (W/m²), if displayed
    // What a user can act on: the radiosity still unshot, estimated by the ambient term
    // (eqs. 4-6: ρ̄ · R · unshot / total area), relative to the mean baked radiosity. In a
    // closed scene it is the expected mean shortfall; an open scene loses some of it.
    double estimated_error = 0.0;
    double mean_radiosity = 0.0;   // area-weighted luminance, W/m²
    std::string units = "radiometric";
    std::map<std::string, std::string> gpu;
    std::vector<EffectDecision> effects;
};

struct ResultPage {
    int mesh = 0;
    int size = 0;
    std::vector<float> radiosity;   // size² RGBA, row 0 = v 0
    std::vector<float> irradiance;  // size² RGBA
};

struct Result {
    std::vector<ResultPage> pages;
    AtlasLayout layout;
    Stats stats;

    // Bilinear sample of the display pages (dilated) at points on mesh triangles, as a
    // renderer with GL_LINEAR filtering would see them. Skipped triangles give zero.
    std::vector<glm::vec3> sample(int mesh, const std::vector<int>& triangles,
                                  const std::vector<glm::vec2>& barycentrics, bool irradiance) const;
};

}  // namespace rb
