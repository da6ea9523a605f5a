#version 450 core
// Energy check of one element shot, between shot_sum and shot_apply: the partial sums
// reduced once to the shot's scale (covered / taken). shot_apply.comp used to repeat this
// reduction in every one of its workgroups: at 1 M elements 4 000 groups each read 4 000
// partials, 16 loads per element per shot.
layout(local_size_x = 256) in;
layout(std430, binding = 9) readonly buffer Partials { vec4 partials[]; };
layout(std430, binding = 22) writeonly buffer Scale { float shot_scale; float back_share; };
// back_share: the cosine-weighted share of the map that shows back faces (the shot point is
// inside something where it is most of it: Engine::shoot_cluster).
uniform int u_partials;
uniform float u_shooter_area;
shared vec4 s_sum[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    vec4 acc = vec4(0.0);
    for (int k = int(lid); k < u_partials; k += 256) acc += partials[k];
    s_sum[lid] = acc;
    barrier();
    for (uint k = 128u; k > 0u; k >>= 1u) {
        if (lid < k) s_sum[lid] += s_sum[lid + k];
        barrier();
    }
    if (lid == 0u) {
        float taken = s_sum[0].x / max(u_shooter_area, 1e-30);  // Σ F_i A_i / A_s
        float covered = s_sum[0].z > 0.0 ? s_sum[0].y / s_sum[0].z : 0.0;
        shot_scale = taken > 0.0 ? clamp(covered / taken, 0.5, 2.0) : 1.0;
        back_share = s_sum[0].z > 0.0 ? s_sum[0].w / s_sum[0].z : 0.0;
    }
}
