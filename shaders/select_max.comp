#version 450 core
// Shooter selection, second reduction: the triangle of highest residual power, and the
// total unshot power (for convergence and the ambient term, eq. 4), in one pass.
layout(local_size_x = 1024) in;
layout(std430, binding = 5) readonly buffer TriPower { vec4 tri_power[]; };
layout(std430, binding = 6) writeonly buffer Selection {
    vec4 sel_total;       // unshot power rgb, capture-weighted luminance
    ivec4 sel_best;       // triangle index (-1 if none), unused
    vec4 sel_best_power;  // rgb, capture-weighted luminance
};
uniform int u_tri_count;
shared vec4 s_total[1024];
shared float s_best[1024];
shared int s_index[1024];
void main() {
    uint lid = gl_LocalInvocationID.x;
    vec4 tot = vec4(0.0);
    float best = 0.0;
    int index = -1;
    for (int i = int(lid); i < u_tri_count; i += 1024) {
        vec4 p = tri_power[i];
        tot += p;
        if (p.w > best) { best = p.w; index = i; }
    }
    s_total[lid] = tot;
    s_best[lid] = best;
    s_index[lid] = index;
    barrier();
    for (uint s = 512u; s > 0u; s >>= 1u) {
        if (lid < s) {
            s_total[lid] += s_total[lid + s];
            float b = s_best[lid + s];
            int j = s_index[lid + s];
            // ties go to the lower index, so the order is deterministic
            if (j >= 0 && (b > s_best[lid] || (b == s_best[lid] && (s_index[lid] < 0 || j < s_index[lid])))) {
                s_best[lid] = b;
                s_index[lid] = j;
            }
        }
        barrier();
    }
    if (lid == 0u) {
        sel_total = s_total[0];
        sel_best = ivec4(s_index[0], 0, 0, 0);
        sel_best_power = s_index[0] >= 0 ? tri_power[s_index[0]] : vec4(0.0);
    }
}
