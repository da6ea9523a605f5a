#version 450 core
// Shooter selection with refined clusters (atlas/cluster_probe.h): a cluster split near the
// surfaces it lights still competes as its unsplit parent, so splitting changes how a shot
// is made, never the order in which light is distributed (small pieces of a floor would
// otherwise each lose to large open-air clusters). Per parent: its children's power summed
// and their brightest triangle. One workgroup per parent.
layout(local_size_x = 64) in;
layout(std430, binding = 12) readonly buffer ClusterPower { vec4 cluster_power[]; };
layout(std430, binding = 13) readonly buffer ClusterBest { vec4 cluster_best[]; };  // tri bits, luminance
layout(std430, binding = 25) readonly buffer ParentRanges { ivec4 parent_ranges[]; };  // first child, count
layout(std430, binding = 26) writeonly buffer ParentPower { vec4 parent_power[]; };
layout(std430, binding = 27) writeonly buffer ParentBest { vec4 parent_best[]; };
uniform int u_parent_count;
shared vec4 s_sum[64];
shared float s_best[64];
shared int s_index[64];
void main() {
    int p = int(gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x);
    if (p >= u_parent_count) return;  // uniform across the workgroup
    uint lid = gl_LocalInvocationID.x;
    ivec4 r = parent_ranges[p];
    vec4 acc = vec4(0.0);
    float best = -1.0;
    int index = -1;
    for (int i = int(lid); i < r.y; i += 64) {
        int c = r.x + i;
        acc += cluster_power[c];
        vec4 b = cluster_best[c];
        int t = floatBitsToInt(b.x);
        if (t >= 0 && (b.y > best || (b.y == best && t < index))) { best = b.y; index = t; }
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
        parent_power[p] = s_sum[0];
        parent_best[p] = vec4(intBitsToFloat(s_index[0]), max(s_best[0], 0.0), 0.0, 0.0);
    }
}
