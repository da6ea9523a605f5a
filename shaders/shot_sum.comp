#version 450 core
// Energy check of one element shot, first pass: partial sums of what the receivers take
// (Σ F_i A_i) and of what the visibility map shows covered, cosine-weighted
// (Σ cosθ dω / π over covered texels = the exact form factor from the shooter's point to
// everything it sees, by Nusselt's analogue), plus the same weight over the whole disc;
// only their ratio is used, so the weights drop constant factors. w: the same over back faces.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 9) writeonly buffer Partials { vec4 partials[]; };
uniform int u_elem_count;
uniform int u_vis_res;
uniform sampler2D u_front;
shared vec4 s_sum[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int i = int(gl_GlobalInvocationID.x);
    vec4 acc = vec4(0.0);
    if (i < u_elem_count) acc.x = taken(elems[i], shot_ff[i]);
    // Every second texel in x and y: the coverage is a smooth integral, a quarter of the
    // samples changes it by far less than the per-shot error it corrects, and this pass was
    // most of the cost of a normalised shot on llvmpipe (262k texels at 512²).
    int half_res = u_vis_res / 2;
    if (i < half_res * half_res) {
        ivec2 t = 2 * ivec2(i % half_res, i / half_res);
        vec2 s = texel_centre(t, u_vis_res);
        float r2 = dot(s, s);
        if (r2 < 1.0) {
            // Stereographic: cosθ = (1-r²)/(1+r²), dω = 4/(1+r²)² dA on the screen.
            float w = (1.0 - r2) / (1.0 + r2) / ((1.0 + r2) * (1.0 + r2));
            acc.z = w;
            float front = texelFetch(u_front, t, 0).r;
            if (front > 0.5) acc.y = w;  // cleared to 0: set only by front faces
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
