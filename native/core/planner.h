// The effect planner: before solving, decide which effects this scene calls for and say why
// (mission: simulate only what the scene needs). The engine reads these decisions; the
// Result carries them to Blender's report as stats["effects"].
#pragma once

#include <vector>

#include "core/result.h"
#include "core/scene.h"
#include "core/settings.h"

namespace rb {

// mean_reflectance: area-weighted luminance of the elements' reflectance (albedo textures
// included), which sets how often a watt is re-shot, 1/(1-rho), and so how much a per-shot
// error is multiplied (the engine computes it for the ambient term, eq. 6).
// sky_share: the most the uniform sky can add as a share of all light (Engine::sky_share),
// -1 without a sky; below 1 - target_convergence the sky is left out.
// elements: the atlas's element count (0 where not yet known: triangles alone decide).
std::vector<EffectDecision> plan_effects(const Scene& scene, const Settings& settings, double mean_reflectance,
                                         double sky_share = -1.0, size_t elements = 0);
// The shot cache (gpu/shot_cache.h): on when the form-factor rows of every shooter block
// (`blocks`, an upper bound) over `elements` receivers fit Settings::shot_cache_mb, so that
// every re-shot replays its row; off where they do not (a partly filled cache would still
// cost its whole budget in memory for the few triangles it holds).
EffectDecision plan_shot_cache(const Settings& settings, size_t elements, size_t blocks);
// The receiver hierarchy's rule (Settings::receiver_hierarchy; Auto: from as many triangles as
// shooter clusters, or from k_hierarchy_elements elements), shared with the memory estimate.
bool plans_receiver_hierarchy(const Settings& settings, size_t triangles, size_t elements);
bool effect_on(const std::vector<EffectDecision>& plan, const std::string& name);

}  // namespace rb
