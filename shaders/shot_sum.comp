#version 450 core
// Energy check of one element shot, first pass: partial sums of what the receivers take
// (Σ F_i A_i) and of what the visibility map shows covered, cosine-weighted
// (Σ cosθ dω / π over covered texels = the exact form factor from the shooter's point to
// everything it sees, by Nusselt's analogue), plus the same weight over the whole disc.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 9) writeonly buffer Partials { vec4 partials[]; };
uniform int u_elem_count;
uniform int u_vis_res;
uniform sampler2D u_depth;
uniform sampler2D u_front;
shared vec3 s_sum[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int i = int(gl_GlobalInvocationID.x);
    vec3 acc = vec3(0.0);
    if (i < u_elem_count) acc.x = shot_ff[i] * elems[i].pos_area.w;
    int texels = u_vis_res * u_vis_res;
    if (i < texels) {
        ivec2 t = ivec2(i % u_vis_res, i / u_vis_res);
        vec2 s = (vec2(t) + 0.5) / float(u_vis_res) * 2.0 - 1.0;
        float r2 = dot(s, s);
        if (r2 < 1.0) {
            // Stereographic: cosθ = (1-r²)/(1+r²), dω = 4/(1+r²)² dA on the screen.
            float px = 2.0 / float(u_vis_res);
            float w = (1.0 - r2) / (1.0 + r2) * 4.0 / ((1.0 + r2) * (1.0 + r2)) * px * px / 3.14159265358979;
            acc.z = w;
            if (texelFetch(u_depth, t, 0).r < 1.0 && texelFetch(u_front, t, 0).r > 0.5) acc.y = w;
        }
    }
    s_sum[lid] = acc;
    barrier();
    for (uint k = 128u; k > 0u; k >>= 1u) {
        if (lid < k) s_sum[lid] += s_sum[lid + k];
        barrier();
    }
    if (lid == 0u) partials[gl_WorkGroupID.x] = vec4(s_sum[0], 0.0);
}
