#version 450 core
// shot_sum.comp for a shot gathered through the receiver hierarchy: Σ F_i A_i from the
// coarse receivers (F_c times the block's area) and, for those too near the shooter (F_c =
// -1: coarse_near.comp listed their elements), from their fine elements; the map's coverage
// as in shot_sum.comp. Each invocation sums a run of u_chunk consecutive coarse receivers
// and reads a receiver's element only where the shot reached it: one invocation per coarse
// receiver, each reading its element, was 22% of the 198 k-triangle scaling scene's solve
// (normalise). In index order, not over the shot's lists: their order depends on which of
// llvmpipe's threads appended first, and a sum in that order made two bakes of the same
// scene differ in the last bits (tests/python/test_background_setup.py).
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 9) writeonly buffer Partials { vec4 partials[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };
layout(std430, binding = 21) readonly buffer Coarse { Elem coarse[]; };
uniform int u_coarse_count;
uniform int u_chunk;
uniform int u_vis_res;
uniform sampler2D u_front;
shared vec4 s_sum[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int i = int(gl_GlobalInvocationID.x);
    vec4 acc = vec4(0.0);
    int end = min(u_coarse_count, (i + 1) * u_chunk);
    for (int c = i * u_chunk; c < end; ++c) {
        float f = coarse_ff[c];
        if (f > 0.0) {
            acc.x += taken(coarse[c], f);
        } else if (f < 0.0) {
            ivec2 r = coarse_ranges[c];
            for (int m = 0; m < r.y; ++m) {
                int e = coarse_members[r.x + m];
                acc.x += taken(elems[e], shot_ff[e]);
            }
        }
    }
    int half_res = u_vis_res / 2;  // every second texel, as shot_sum.comp
    if (i < half_res * half_res) {
        ivec2 t = 2 * ivec2(i % half_res, i / half_res);
        vec2 s = texel_centre(t, u_vis_res);
        float r2 = dot(s, s);
        if (r2 < 1.0) {
            float w = (1.0 - r2) / (1.0 + r2) / ((1.0 + r2) * (1.0 + r2));
            acc.z = w;
            float front = texelFetch(u_front, t, 0).r;
            if (front > 0.5) acc.y = w;
            else if (front > 0.2) acc.w = w;  // a back face (visibility.frag)
        }
    }
    s_sum[lid] = acc;
    barrier();
    for (uint k = 128u; k > 0u; k >>= 1u) {
        if (lid < k) s_sum[lid] += s_sum[lid + k];
        barrier();
    }
    if (lid == 0u) partials[gl_WorkGroupID.x] = s_sum[0];
}
