#version 450 core
// Receiver hierarchy, last pass of a deferred shot (Engine::apply_shot): only what the shot
// reached takes it. Over the coarse list (the coarse receivers receiver_cull.comp found
// reachable, since gathered), every fine element of a block takes the block's form factor;
// over the near list (coarse_near.comp: the fine elements of blocks near the shooter), each
// element its own. shot_apply.comp's pass over every fine element did the same with one
// invocation per element, most of which the shot did not reach (issue 10); it stays for
// shots that store a cache row, which needs every element. The same arithmetic, so the
// same values.
// COARSE_TO_ACC (the coarse list): each coarse receiver adds its light to coarse_acc, which
// coarse_flush.comp hands to its fine elements once for all the shots since the last flush
// (before a shooter's build, a read-back, a refinement): at 198 k triangles the walk over the
// fine elements of every reached block was 19 of the 20 ms this pass took per shot.
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 17) readonly buffer List { uint list_count; uint list_pad[3]; int list[]; };
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };
layout(std430, binding = 22) readonly buffer Scale { float shot_scale; };
#ifdef COARSE_TO_ACC
layout(std430, binding = 2) buffer CoarseAcc { vec4 coarse_acc[]; };
#endif
uniform bool u_coarse_list;  // the list holds coarse receivers (else fine elements)
uniform bool u_normalised;

void take(int e, float f) {
    vec3 irr = f * sv.radiosity;
    vec3 db = shooting_rho(elems[e]) * irr;
    residual[e].rgb += db;
    irradiance[e].rgb += irr;
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= list_count) return;
    int k = list[i];
    float f = u_coarse_list ? coarse_ff[k] : shot_ff[k];
    f = f > 0.0 ? f * (u_normalised ? shot_scale : 1.0) : 0.0;
    if (f <= 0.0) return;
#ifdef COARSE_TO_ACC
    coarse_acc[k].rgb += f * sv.radiosity;  // one list entry per coarse receiver: no race
#else
    if (!u_coarse_list) {
        take(k, f);
        return;
    }
    ivec2 r = coarse_ranges[k];
    for (int m = 0; m < r.y; ++m) take(coarse_members[r.x + m], f);
#endif
}
