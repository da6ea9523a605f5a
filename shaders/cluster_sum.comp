#version 450 core
// Shooter selection with clusters (atlas/clusters.h): unshot power of every cluster, the
// sum of its triangles' (select_triangles.comp), and its brightest triangle, which shoots
// alone when it holds most of the cluster's power. One workgroup per cluster.
layout(local_size_x = 64) in;
layout(std430, binding = 5) readonly buffer TriPower { vec4 tri_power[]; };
layout(std430, binding = 10) readonly buffer ClusterTris { int cluster_tris[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 12) writeonly buffer ClusterPower { vec4 cluster_power[]; };
layout(std430, binding = 13) writeonly buffer ClusterBest { vec4 cluster_best[]; };  // tri bits, luminance
uniform int u_cluster_count;
shared vec4 s_sum[64];
shared float s_best[64];
shared int s_index[64];
void main() {
    int c = int(gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x);
    if (c >= u_cluster_count) return;  // uniform across the workgroup
    uint lid = gl_LocalInvocationID.x;
    ivec4 r = cluster_ranges[c];
    vec4 acc = vec4(0.0);
    float best = -1.0;
    int index = -1;
    for (int i = int(lid); i < r.y; i += 64) {
        int t = cluster_tris[r.x + i];
        vec4 p = tri_power[t];
        acc += p;
        if (p.w > best || (p.w == best && t < index)) { best = p.w; index = t; }
    }
    s_sum[lid] = acc;
    s_best[lid] = best;
    s_index[lid] = index;
    barrier();
    for (uint s = 32u; s > 0u; s >>= 1u) {
        if (lid < s) {
            s_sum[lid] += s_sum[lid + s];
            float b = s_best[lid + s];
            int j = s_index[lid + s];
            if (j >= 0 && (b > s_best[lid] || (b == s_best[lid] && (s_index[lid] < 0 || j < s_index[lid])))) {
                s_best[lid] = b;
                s_index[lid] = j;
            }
        }
        barrier();
    }
    if (lid == 0u) {
        cluster_power[c] = s_sum[0];
        cluster_best[c] = vec4(intBitsToFloat(s_index[0]), max(s_best[0], 0.0), 0.0, 0.0);
    }
}
