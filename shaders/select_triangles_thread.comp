#version 450 core
// Shooter selection, first pass, for small tiles: one invocation per triangle sums its
// elements' unshot power (select_triangles.comp gives each triangle a 64-wide workgroup,
// which suits large tiles; at 8-16 texels most of its lanes idle, and a software
// rasteriser pays for every lane: 24 ms of a 96 ms iteration at 10 k triangles, tile 8).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 3) readonly buffer Residual { vec4 residual[]; };
layout(std430, binding = 5) writeonly buffer TriPower { vec4 tri_power[]; };
layout(std430, binding = 24) readonly buffer Capture { float capture[]; };  // Engine::seed_capture
// The light a triangle's coarse receivers hold for its elements (coarse_acc, not yet handed
// on: coarse_flush.comp) as unshot power: Σ A ρ E over a receiver's elements is its area
// times its area-weighted reflectance (atlas/coarse_receivers.h), none for passive ones.
layout(std430, binding = 2) readonly buffer CoarseAcc { vec4 coarse_acc[]; };
layout(std430, binding = 16) readonly buffer TriCoarse { int tri_coarse[]; };  // first per triangle, + end
layout(std430, binding = 21) readonly buffer Coarse { Elem coarse[]; };
vec3 held_power(int c) { return shooting_rho(coarse[c]) * elem_area(coarse[c]) * coarse_acc[c].rgb; }
uniform int u_tri_count;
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
    tri_power[tri] = vec4(acc, luminance(acc) * capture[tri]);  // as select_triangles.comp
}
