#version 450 core
// Receiver hierarchy, last pass of a deferred shot (Engine::apply_listed): only what the
// shot reached takes it. shot_apply.comp's pass over every fine element did the same with
// one invocation per element, most of which the shot did not reach (issue 10); it stays for
// shots that store a cache row, which needs every element. The same arithmetic, so the
// same values.
// - Over the near list (coarse_near.comp: the fine elements of blocks near the shooter),
//   each element takes its own form factor.
// - COARSE_TO_ACC, over the coarse list (the coarse receivers receiver_cull.comp found
//   reachable, since gathered): each adds its light to coarse_acc, which coarse_flush.comp
//   hands to its fine elements once for all the shots since the last flush (before a
//   shooter's build, a read-back, a refinement). At 198 k triangles walking the fine
//   elements of every reached block here was 19 of the 20 ms this pass took per shot.
layout(local_size_x = 64) in;
layout(std430, binding = 17) readonly buffer List { uint list_count; uint list_pad[3]; int list[]; };
layout(std430, binding = 22) readonly buffer Scale { float shot_scale; };
uniform bool u_normalised;
#ifdef COARSE_TO_ACC
layout(std430, binding = 2) buffer CoarseAcc { vec4 coarse_acc[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
float factor(int k) { return coarse_ff[k]; }
#else
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
float factor(int k) { return shot_ff[k]; }
#endif

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    if (i >= list_count) return;
    int k = list[i];
    float f = factor(k);
    f = f > 0.0 ? f * (u_normalised ? shot_scale : 1.0) : 0.0;
    if (f <= 0.0) return;
    vec3 irr = f * sv.radiosity;
#ifdef COARSE_TO_ACC
    coarse_acc[k].rgb += irr;  // one list entry per coarse receiver: no race
#else
    residual[k].rgb += shooting_rho(elems[k]) * irr;
    irradiance[k].rgb += irr;
#endif
}
