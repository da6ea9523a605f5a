#version 450 core
// Energy check of one element shot, last pass: the receivers' form factors are scaled so
// that together they take exactly the covered fraction of the shooter's hemisphere (what a
// closed room must absorb; an open scene keeps its sky fraction). This removes the few per
// cent that discretised form factors gain or lose per shot, which high reflectances would
// otherwise compound into a large bias (1/(1-rho) bounces). The scale: shot_scale.comp.
// Through the receiver hierarchy an element takes its coarse receiver's form factor, or
// its own (shot_ff) where that receiver was near the shooter (-1); this pass over every
// element serves those shots only when they store a cache row (else listed_apply.comp).
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 16) readonly buffer CoarseOf { int coarse_of[]; };
layout(std430, binding = 22) readonly buffer Scale { float shot_scale; };
// Shot cache (gpu/shot_cache.h): the row this block's later shots replay; a replay is this
// program again with the row bound as ShotFactors, unscaled and storing nothing.
layout(std430, binding = 28) writeonly buffer Row { float row[]; };
uniform bool u_store_row;
uniform bool u_normalised;  // false: a shot deferred only to store its row, scale 1
uniform int u_elem_count;
uniform bool u_from_coarse;
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= u_elem_count) return;
    float f = u_from_coarse ? coarse_ff[coarse_of[e]] : -1.0;
    if (f < 0.0) f = shot_ff[e];
    f = f > 0.0 ? f * (u_normalised ? shot_scale : 1.0) : 0.0;
    if (u_store_row) row[e] = f;
    if (f <= 0.0) return;
    vec3 irr = f * sv.radiosity;
    vec3 db = shooting_rho(elems[e]) * irr;
    residual[e].rgb += db;
    irradiance[e].rgb += irr;
}
