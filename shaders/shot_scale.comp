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
// A cluster shot (else -1): a map that shows mostly back faces (more than u_buried_share)
// says its point lies inside an object, where the normalisation would deliver half of the
// shot's power at most. The shot is then undone (scale 0: nothing applied, the members keep
// their power: cluster_zero.comp) and the cluster moves to its brightest member
// (shot_view.comp), once; decided here so that the CPU reads nothing back.
uniform int u_cluster;
uniform float u_buried_share;
layout(std430, binding = 7) readonly buffer Shooters { Shooter shooters[]; };
layout(std430, binding = 25) buffer ClusterFlags { uint undo; uint buried; uint flags_pad[2]; uint moved[]; };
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
        float taken = s_sum[0].x / max(sv.area, 1e-30);  // Σ F_i A_i / A_s
        float covered = s_sum[0].z > 0.0 ? s_sum[0].y / s_sum[0].z : 0.0;
        float back = s_sum[0].z > 0.0 ? s_sum[0].w / s_sum[0].z : 0.0;
        shot_scale = taken > 0.0 ? clamp(covered / taken, 0.5, 2.0) : 1.0;
        back_share = back;
        if (u_cluster >= 0) {
            bool again = back > u_buried_share && moved[u_cluster] == 0u &&
                         shooters[1].pos_area.xyz != shooters[0].pos_area.xyz;
            undo = again ? 1u : 0u;
            if (again) {
                moved[u_cluster] = 1u;
                buried += 1u;
                shot_scale = 0.0;
            }
        }
    }
}
