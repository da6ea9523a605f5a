#version 450 core
// shot_sum.comp for a shot gathered through the receiver hierarchy: Σ F_i A_i from the
// coarse receivers the shot listed (F_c times the block's area) and from the near list's fine
// elements, so that the pass reads only what the shot reached; the map's coverage as in
// shot_sum.comp. Both lists in strides over a fixed grid (Engine::shot_scale): a pass over
// every coarse receiver was 22% of the 198 k-triangle scaling scene's solve (normalise).
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 9) writeonly buffer Partials { vec4 partials[]; };
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 16) readonly buffer CoarseList { uint coarse_count; uint coarse_pad[3]; int coarse_list[]; };
layout(std430, binding = 17) readonly buffer List { uint list_count; uint list_pad[3]; int list[]; };
layout(std430, binding = 21) readonly buffer Coarse { Elem coarse[]; };
uniform int u_vis_res;
uniform sampler2D u_front;
shared vec4 s_sum[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int i = int(gl_GlobalInvocationID.x);
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    vec4 acc = vec4(0.0);
    for (uint k = uint(i); k < coarse_count; k += stride) {
        int c = coarse_list[k];
        acc.x += taken(coarse[c], max(coarse_ff[c], 0.0));
    }
    for (uint k = uint(i); k < list_count; k += stride) {
        int e = list[k];
        acc.x += taken(elems[e], shot_ff[e]);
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
