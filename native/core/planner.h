// The effect planner: before solving, decide which effects this scene calls for and say why
// (mission: simulate only what the scene needs). The engine reads these decisions; the
// Result carries them to Blender's report as stats["effects"].
#pragma once

#include <vector>

#include "core/result.h"
#include "core/scene.h"
#include "core/settings.h"

namespace rb {

std::vector<EffectDecision> plan_effects(const Scene& scene, const Settings& settings);
bool effect_on(const std::vector<EffectDecision>& plan, const std::string& name);

}  // namespace rb
