#include "core/planner.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace rb {
namespace {

// Settings::normalize_shots (Auto). Measured against the reference: office (rho 0.9 room,
// mean 0.887 with its black panel) bias +2.7% -> -0.8% with it; Cornell room (mean 0.60)
// +0.2% -> -2.8%: below, the block-centre view it scales to costs more than it saves.
constexpr double k_normalise_reflectance = 0.85;

// Settings::shooter_clusters (Auto): from this many triangles on, progressive radiosity's
// one-triangle-per-iteration cost (iterations grow with the triangle count, each walks the
// whole scene) outgrows what clusters cost in accuracy (tests/bench/bench_scaling.py).
constexpr size_t k_cluster_triangles = 2000;
// Settings::receiver_hierarchy (Auto) also from this many elements, whatever the triangle
// count: each shot walks every element, and a texel density gives a few large triangles
// millions of them (the street sample at 32 texels/m: 468 triangles, 4.3 M elements, 4 s per
// reflected shot gathered per texel). The Balanced preset's element budget (presets.py).
constexpr size_t k_hierarchy_elements = size_t(1) << 20;

std::string count(size_t n, const char* what) { return std::to_string(n) + " " + what; }

std::string percent(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, share < 0.1 ? "%.2g%%" : "%.0f%%", 100.0 * std::max(share, 0.0));
    return buf;
}

std::string fixed(double v, int digits) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

std::vector<EffectDecision> plan_effects(const Scene& scene, const Settings& settings, double mean_reflectance,
                                         double sky_share, size_t elements) {
    size_t emissive = 0, normal_mapped = 0, textured = 0, triangles = 0, own_density = 0;
    bool grey = true;
    auto is_grey = [](const glm::vec3& c) { return c.x == c.y && c.y == c.z; };
    for (const auto& l : scene.point_lights) grey = grey && is_grey(l.intensity);
    for (const auto& l : scene.spot_lights) grey = grey && is_grey(l.intensity);
    for (const auto& l : scene.directional_lights) grey = grey && is_grey(l.irradiance);
    for (const auto& l : scene.luminaires) grey = grey && is_grey(l.color);
    grey = grey && is_grey(scene.sky.radiance);
    for (const auto& m : scene.meshes) {
        for (const auto& r : m.reflectance) grey = grey && is_grey(r);
        for (const auto& e : m.emission) grey = grey && is_grey(e);
        grey = grey && !m.has_albedo_texture();
        for (const auto& e : m.emission) emissive += emits(e);
        normal_mapped += m.has_normal_map();
        triangles += m.triangle_count();
        textured += m.has_albedo_texture();
        own_density += m.tile_size == 0 && m.texels_per_metre > 0.0;
    }
    const size_t points = scene.point_lights.size() + scene.spot_lights.size();
    std::vector<EffectDecision> plan;
    plan.push_back({"emissive_meshes", emissive > 0,
                    emissive ? count(emissive, "emissive triangles shoot from the start")
                             : "no emissive triangle: meshes only shoot reflected light"});
    plan.push_back({"point_lights", points > 0,
                    points ? count(points, "point/spot lights, two hemisphere maps at most each")
                           : "no point or spot light"});
    plan.push_back({"light_distribution_textures", !scene.luminaires.empty(),
                    scene.luminaires.empty() ? "no luminaire with a photometric file: no LDT lookups"
                                             : count(scene.luminaires.size(), "luminaires sample their LDT")});
    plan.push_back({"directional_lights", !scene.directional_lights.empty(),
                    scene.directional_lights.empty() ? "no sun" : "orthographic visibility map per sun"});
    const bool sky_on = scene.has_sky() && sky_share >= 1.0 - settings.target_convergence;
    const std::string share = percent(sky_share);
    plan.push_back({"sky_light", sky_on,
                    !scene.has_sky() ? "no sky: the world lights nothing"
                    : sky_on ? "uniform sky from " + std::to_string(scene.sky.directions) +
                                   " directions, an orthographic visibility map each (at most " + share +
                                   " of the light)"
                             : "the sky adds at most " + share + " of the light, less than the " +
                                   percent(1.0 - settings.target_convergence) +
                                   " the target convergence leaves: not shot"});
    plan.push_back({"normal_mapping", normal_mapped > 0,
                    normal_mapped ? count(normal_mapped, "meshes with normal maps perturb their elements' normals")
                                  : "no material has a normal map: interpolated normals only"});
    plan.push_back({"albedo_textures", textured > 0,
                    textured ? count(textured, "meshes take per-element reflectance from a texture")
                             : "reflectance per triangle"});
    const std::string own = own_density ? count(own_density, "meshes at their own texels/m") : "";
    plan.push_back({"texel_density", settings.texels_per_metre > 0.0 || own_density > 0,
                    settings.texels_per_metre > 0.0
                        ? "tiles sized from each triangle's longest edge at " + std::to_string(int(settings.texels_per_metre)) +
                              " texels/m" + (own_density ? "; " + own : "")
                    : own_density ? own + ", the others uniform " + std::to_string(settings.tile_size) + "-texel tiles"
                                  : "uniform " + std::to_string(settings.tile_size) + "-texel tiles (the paper's mode)"});
    plan.push_back({"normal_map_resolution", settings.match_normal_maps && normal_mapped > 0,
                    !settings.match_normal_maps ? "off (match_normal_maps = False)"
                    : normal_mapped ? "tiles of normal-mapped meshes follow their map's resolution (paper 3.3)"
                                    : "no normal map to match"});
    plan.push_back({"region_check", false,  // decided at the target (gpu/engine_regions.cpp)
                    settings.region_check ? "decided at the target convergence" : "off (region_check = False)"});
    plan.push_back({"adaptive_subdivision", false,
                    settings.subdivision_levels > 0 ? "decided per shooter (shadow boundaries)"
                                                    : "off (subdivision_levels = 0)"});
    // Considered and measured: a grey scene costs the same per iteration as a coloured one
    // (18.1 vs 17.8 ms, 3x3-split room, llvmpipe): R, G, B ride in one vec4 through every
    // pass, and the per-element form factor and visibility, which dominate, are shared.
    plan.push_back({"single_channel", false,
                    grey ? "grey scene, but one channel would cost the same: RGB shares every vec4 operation"
                         : "coloured scene: three channels"});
    {
        const double rho = mean_reflectance;
        const bool on = settings.normalize_shots == Switch::On ||
                        (settings.normalize_shots == Switch::Auto && rho >= k_normalise_reflectance);
        std::string why = "mean reflectance " + fixed(rho, 3) + ": a watt is shot ~" +
                          fixed(1.0 / std::max(1.0 - rho, 1e-4), 0) + " times";
        if (settings.normalize_shots == Switch::Auto)
            why += on ? ", so every shot is scaled to its map's covered hemisphere"
                      : "; below " + fixed(k_normalise_reflectance, 2) + " per-shot scaling costs more accuracy than it saves";
        else
            why = (on ? "on" : "off") + std::string(" (normalize_shots = ") + (on ? "True" : "False") + "), " + why;
        plan.push_back({"shot_normalisation", on, why});
    }
    bool clusters = false;
    {
        const bool on = settings.shooter_clusters == Switch::On ||
                        (settings.shooter_clusters == Switch::Auto && triangles >= k_cluster_triangles);
        clusters = on;
        std::string why = count(triangles, "triangles");
        if (settings.shooter_clusters != Switch::Auto)
            why = (on ? "on" : "off") + std::string(" (shooter_clusters = ") + (on ? "True" : "False") + "), " + why;
        else
            why += on ? ": reflected light shoots from clusters of nearly coplanar triangles (" +
                            std::to_string(settings.cluster_cells) + " cells along the scene, split up to " +
                            std::to_string(settings.cluster_splits) + " times near what they light)"
                      : ": below " + std::to_string(k_cluster_triangles) + " every triangle shoots on its own";
        plan.push_back({"shooter_clusters", on, why});
    }
    {
        const bool on = plans_receiver_hierarchy(settings, triangles, elements);
        const int b = 1 << settings.receiver_level;
        std::string why = count(triangles, "triangles") + (elements ? ", " + count(elements, "elements") : "");
        if (settings.receiver_hierarchy != Switch::Auto)
            why = (on ? "on" : "off") + std::string(" (receiver_hierarchy = ") + (on ? "True" : "False") + "), " + why;
        else
            why += on ? ": reflected light is gathered once per " + std::to_string(b) + "x" + std::to_string(b) +
                            " texel block away from its shooter" +
                            (settings.receiver_world_size ? std::string(" (one level coarser where a tile's texels are at least twice "
                                                                        "as fine as the scene's)")
                                                          : std::string()) +
                            "; direct light per texel"
                      : ": below " + std::to_string(k_cluster_triangles) + " triangles and " +
                            std::to_string(k_hierarchy_elements) + " elements every texel gathers every shot";
        plan.push_back({"receiver_hierarchy", on, why});
    }
    {
        const bool many = elements >= k_hierarchy_elements;
        const bool on = settings.batched_selection == Switch::On ||
                        (settings.batched_selection == Switch::Auto && (clusters || many));
        const std::string batch = "one reduction picks up to 16 shooters within 1/4 of the best's unshot power";
        std::string why;
        if (settings.batched_selection != Switch::Auto)
            why = (on ? "on" : "off") + std::string(" (batched_selection = ") + (on ? "True" : "False") + ")" +
                  (on ? ": " + batch : std::string(": every shot is selected by its own reduction"));
        else if (many)
            why = count(elements, "elements") + ": " + batch + " (each reduction is a pass over every element)";
        else if (on)
            why = "shooter clusters: " + batch + " (whole-cluster shots)";
        else
            why = "below " + std::to_string(k_hierarchy_elements) +
                  " elements every shot is selected by its own reduction (the paper's arg-max)";
        plan.push_back({"batched_selection", on, why});
    }
    plan.push_back({"ambient_term", settings.ambient,
                    settings.ambient ? "ambient estimate (eqs. 4-6) added to the displayed result"
                                     : "off: output is the shot radiosity only"});
    return plan;
}

EffectDecision plan_shot_cache(const Settings& settings, size_t elements, size_t blocks) {
    const double mb = double(blocks) * double(elements) * sizeof(float) / (1024.0 * 1024.0);
    const std::string size = mb < 1.0 ? fixed(mb * 1024.0, 0) + " kB" : fixed(mb, mb < 10.0 ? 1 : 0) + " MB";
    const std::string need =
        count(blocks, "shooter blocks") + " x " + count(elements, "elements") + " = " + size + " of form-factor rows";
    if (settings.shot_cache_mb <= 0) return {"shot_cache", false, "off (shot_cache_mb = 0)"};
    if (mb > double(settings.shot_cache_mb))
        return {"shot_cache", false,
                need + " > shot_cache_mb = " + std::to_string(settings.shot_cache_mb) + ": every shot renders its map"};
    return {"shot_cache", true, need + ": a block's later shots replay its first shot's row"};
}

bool plans_receiver_hierarchy(const Settings& settings, size_t triangles, size_t elements) {
    return settings.receiver_hierarchy == Switch::On ||
           (settings.receiver_hierarchy == Switch::Auto &&
            (triangles >= k_cluster_triangles || elements >= k_hierarchy_elements));
}

bool effect_on(const std::vector<EffectDecision>& plan, const std::string& name) {
    for (const auto& e : plan)
        if (e.name == name) return e.on;
    return false;
}

}  // namespace rb
