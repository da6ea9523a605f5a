#version 450 core
// Shooter selection, first reduction (paper 3): residual power of every triangle =
// occupied-only average residual luminance x triangle area = sum of residual x element area,
// weighed by the share of it that will land on the scene (capture, Engine::seed_capture).
// Two forms: a 64-wide workgroup per triangle, which suits large tiles, and, with
// THREAD_PER_TRIANGLE, one invocation per triangle for small ones (at 8-16 texels most of a
// workgroup's lanes idle, and a software rasteriser pays for every lane: 24 ms of a 96 ms
// iteration at 10 k triangles, tile 8).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 3) readonly buffer Residual { vec4 residual[]; };
layout(std430, binding = 5) writeonly buffer TriPower { vec4 tri_power[]; };
layout(std430, binding = 24) readonly buffer Capture { float capture[]; };
// The light a triangle's coarse receivers hold for its elements (coarse_acc, not yet handed
// on: coarse_flush.comp) as unshot power: Σ A ρ E over a receiver's elements is its area
// times its area-weighted reflectance (atlas/coarse_receivers.h), none for passive ones.
layout(std430, binding = 2) readonly buffer CoarseAcc { vec4 coarse_acc[]; };
layout(std430, binding = 16) readonly buffer TriCoarse { int tri_coarse[]; };  // first per triangle, + end
layout(std430, binding = 21) readonly buffer Coarse { Elem coarse[]; };
vec3 held_power(int c) { return shooting_rho(coarse[c]) * elem_area(coarse[c]) * coarse_acc[c].rgb; }
uniform int u_tri_count;

// rgb: the unshot power (convergence, ambient term); w: its luminance weighed by the
// capture, which the arg-max ranks by.
vec4 ranked(int tri, vec3 power) { return vec4(power, luminance(power) * capture[tri]); }

#ifdef THREAD_PER_TRIANGLE
void main() {
    int tri = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (tri >= u_tri_count) return;
    ivec4 info = tris[tri].info;
    vec3 acc = vec3(0.0);
    for (int e = info.x; e < info.x + info.y; ++e) {
        vec4 r = residual[e];  // w: the element's area (Engine::upload)
        acc += r.rgb * r.w;
    }
    for (int c = tri_coarse[tri]; c < tri_coarse[tri + 1]; ++c) acc += held_power(c);
    tri_power[tri] = ranked(tri, acc);
}
#else
shared vec3 s_sum[64];
void main() {
    int tri = int(gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x);
    if (tri >= u_tri_count) return;  // uniform across the workgroup
    uint lid = gl_LocalInvocationID.x;
    ivec4 info = tris[tri].info;
    vec3 acc = vec3(0.0);
    for (int i = int(lid); i < info.y; i += 64) {
        vec4 r = residual[info.x + i];  // w: the element's area (Engine::upload)
        acc += r.rgb * r.w;
    }
    for (int c = tri_coarse[tri] + int(lid); c < tri_coarse[tri + 1]; c += 64) acc += held_power(c);
    s_sum[lid] = acc;
    barrier();
    for (uint s = 32u; s > 0u; s >>= 1u) {
        if (lid < s) s_sum[lid] += s_sum[lid + s];
        barrier();
    }
    if (lid == 0u) tri_power[tri] = ranked(tri, s_sum[0]);
}
#endif
