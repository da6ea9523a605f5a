#version 450 core
// Receiver hierarchy, pass 2 of a shot without normalisation (atlas/coarse_receivers.h):
// every fine element takes its coarse receiver's form factor (visibility included), or joins
// the list of elements that gather.comp evaluates one by one (its block was near the
// shooter). Normalised shots use coarse_near.comp and shot_apply.comp instead. A separate,
// short program on purpose: software rasterisers run every instruction of a shader for
// every invocation (masked SIMD lanes), so a cheap path inside gather.comp would cost as
// much as the full one.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 16) readonly buffer CoarseOf { int coarse_of[]; };
layout(std430, binding = 17) buffer NearList { uint near_count; uint near_pad[3]; int near_list[]; };
uniform int u_elem_count;
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= u_elem_count) return;
    float f = coarse_ff[coarse_of[e]];
    if (f < 0.0) {
        near_list[atomicAdd(near_count, 1u)] = e;
    } else if (f > 0.0) {
        vec3 irr = f * sv.radiosity;
        vec3 db = shooting_rho(elems[e]) * irr;
        residual[e].rgb += db;
        irradiance[e].rgb += irr;
    }
}
