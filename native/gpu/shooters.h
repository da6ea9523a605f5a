// Shooter elements of one triangle shot (paper 3, substructuring) and their adaptive
// coarsening: sibling blocks whose unshot radiosity is nearly uniform shoot as one.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace rb::gpu {

struct ShooterElement {
    glm::vec4 pos_area, normal, power, block;  // mirrors Shooter in common.glsl
};

struct LevelledShooter {
    ShooterElement s;
    int level = 0;  // mip level of its block (its outline: atlas/tile_polygon.h)
};

// Blocks at `level` of a tile with corner `tile_origin` (page texels); those with area.
// Each 2x2 group of siblings whose radiosities (luminance of power / area) are all within
// `tolerance` of the group's mean, every sibling carrying power, becomes its parent block at
// level + 1: area-weighted centre and normal, summed power and area, exactly what
// shooter_build.comp makes at that level. A shot's error from one block comes from the
// radiosity it averages away; where there is little to average, a quarter of the maps and
// gathers gives the same light (the Cornell room: see Settings::merge_tolerance). A group
// with a sibling that holds no power (a shadow edge) keeps its blocks.
std::vector<LevelledShooter> merge_uniform_blocks(const std::vector<ShooterElement>& blocks, int level,
                                                  glm::ivec2 tile_origin, int tile_size, float tolerance);

}  // namespace rb::gpu
