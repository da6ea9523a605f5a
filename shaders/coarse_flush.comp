#version 450 core
// Receiver hierarchy, after a triangle's last block (Engine::flush_coarse): each coarse
// receiver gives the light its blocks summed (gather.comp, u_accumulate) to its fine
// elements, then holds none. The arithmetic of a per-block apply (irradiance E, radiosity
// rho E), over the coarse receivers only: those the shot did not reach hold zero and touch
// no fine element.
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 2) buffer CoarseAcc { vec4 coarse_acc[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };
uniform int u_coarse_count;
void main() {
    int c = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (c >= u_coarse_count) return;
    vec3 irr = coarse_acc[c].rgb;
    if (!any(notEqual(irr, vec3(0.0)))) return;
    coarse_acc[c] = vec4(0.0);
    ivec2 r = coarse_ranges[c];
    for (int m = 0; m < r.y; ++m) {
        int e = coarse_members[r.x + m];
        residual[e].rgb += shooting_rho(elems[e]) * irr;
        irradiance[e].rgb += irr;
    }
}
