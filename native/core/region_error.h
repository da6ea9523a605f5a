// The error still to come, region by region (issue 10's open scenes). The global estimate
// (Engine::remaining_error: unshot power spread over all the area, eqs. 4-6) is a mean: in
// a sun-lit house on a 40 m ground the interior holds under 1% of the power, so at 99.25%
// shot that mean read 0.07% while the interior floor and ceiling were 10% and 19% dark.
//
// Here each shooter cluster gathers what the clusters its probe rays reached still hold
// unshot (atlas/cluster_probe.h's sight: the transport at the clusters' scale, with
// visibility, sampled by 64 cosine-distributed rays): missing irradiance E = Σ_k s_k ΔB_k
// (s_k the share of its rays that reached cluster k's lit side, ΔB_k k's mean unshot
// radiosity), re-reflected R = 1 / (1 - ρ_near c) times (ρ_near the reached clusters'
// reflectance, c the share of rays that reached any). Its error is how far what the
// lightmap shows (the irradiance so far, plus the ambient term where it is on) is from
// that estimate of the truth (so far + missing): |missing - ambient| / (so far + missing).
// In a closed room the ambient term fills in most of it, so there the estimate says how
// wrong the ambient is locally, not how much is unshot.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace rb {

struct RegionSums {             // per cluster, from its elements
    double area = 0.0;          // m²
    double unshot = 0.0;        // luminance of the unshot power, W
    double shown = 0.0;         // luminance of the irradiance x area of its elements that do not emit
    double lit_area = 0.0;      // their area
    double rho_area = 0.0;      // luminance of the reflectance x area
    glm::dvec3 centre_area{0.0};  // Σ position x area
};

struct RegionError {
    double error = 0.0;  // |missing - ambient| / (so far + missing) irradiance, in [0, 1]
    double area = 0.0;   // lit area
    glm::dvec3 centre{0.0};
};

// sight[first[c] .. first[c + 1]) = (cluster, rays that reached it) of `rays` cast from c.
// ambient: the luminance of the ambient irradiance the lightmaps add (0 where it is off).
std::vector<RegionError> region_errors(const std::vector<RegionSums>& sums, const std::vector<int>& first,
                                       const std::vector<glm::ivec2>& sight, int rays, double ambient);

// The largest error among the regions, each counted only where regions at least as bad
// hold `share` of the lit area together: one small cluster's 64 rays do not decide alone.
double worst_region_error(std::vector<RegionError> regions, double share);

}  // namespace rb
