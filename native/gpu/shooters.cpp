#include "gpu/shooters.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace rb::gpu {

std::vector<LevelledShooter> merge_uniform_blocks(const std::vector<ShooterElement>& blocks, int level,
                                                  glm::ivec2 tile_origin, int tile_size, float tolerance) {
    std::vector<LevelledShooter> out;
    const bool can_merge = tolerance > 0.0f && (tile_size >> level) > 1;
    std::map<std::pair<int, int>, std::vector<const ShooterElement*>> groups;
    for (const auto& b : blocks) {
        if (!can_merge) {
            out.push_back({b, level});
            continue;
        }
        const glm::ivec2 local = glm::ivec2(int(b.block.x), int(b.block.y)) - tile_origin;
        groups[{local.x >> (level + 1), local.y >> (level + 1)}].push_back(&b);
    }
    for (const auto& [parent, members] : groups) {
        double area = 0.0;
        float lum = 0.0f;
        bool all_lit = true;
        for (const auto* m : members) {
            area += m->pos_area.w;
            lum += m->power.w;
            all_lit = all_lit && m->power.w > 0.0f;
        }
        const double mean = area > 0.0 ? lum / area : 0.0;
        bool uniform = members.size() > 1 && all_lit && mean > 0.0;
        for (const auto* m : members)
            uniform = uniform && std::abs(m->power.w / m->pos_area.w - mean) <= tolerance * mean;
        if (!uniform) {
            for (const auto* m : members) out.push_back({*m, level});
            continue;
        }
        ShooterElement p{};
        glm::dvec3 centre(0.0), normal(0.0);
        glm::vec3 power(0.0f);
        for (const auto* m : members) {
            centre += glm::dvec3(m->pos_area) * double(m->pos_area.w);
            normal += glm::dvec3(m->normal) * double(m->normal.w);  // w: the sum's length
            power += glm::vec3(m->power);
        }
        const double len = glm::length(normal);
        p.pos_area = glm::vec4(glm::vec3(centre / area), float(area));
        p.normal = glm::vec4(len > 0.0 ? glm::vec3(normal / len) : glm::vec3(0.0f), float(len));
        p.power = glm::vec4(power, lum);
        const glm::ivec2 corner = tile_origin + (glm::ivec2(parent.first, parent.second) << (level + 1));
        p.block = glm::vec4(glm::vec2(corner), 0.0f, 0.0f);
        out.push_back({p, level + 1});
    }
    return out;
}

}  // namespace rb::gpu
