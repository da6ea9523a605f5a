#version 450 core
// The near field of a cluster shot (atlas/cluster_frame.h), before cluster_build.comp zeroes
// the members' residual: their unshot power binned over u_bins x u_bins cells of the
// cluster's plane, one workgroup per cell. sub_discs[b]: power-weighted centre and power
// (luminance); sub_discs[16 + b].x: the area that power is spread over, (Σ B A)² / Σ B² A
// (the cell's member area when its light is even), as cluster_build.comp takes for the
// whole cluster: with the member area, a cell half in a sun patch dimmed the walls beside
// it (eq. 2's π r² + A) and the shot's normalisation gave the deficit to everything else
// (open scene's interior floor, a sun patch on it: ceiling 4.5% brighter than from
// per-triangle shots, 3.9% with this; wall beside a floor, test_cluster_refinement, 6.0%
// -> 4.1% RMS). gather.comp sums one disc per cell for the
// receivers near the cluster.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) readonly buffer Residual { vec4 residual[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 12) readonly buffer ClusterRuns { ivec2 cluster_runs[]; };  // .z, .w of a range: its runs
layout(std430, binding = 29) writeonly buffer SubDiscs { vec4 sub_discs[32]; };
uniform int u_cluster;
uniform int u_bins;
uniform vec3 u_bin_origin, u_bin_u, u_bin_v;
shared vec4 s_p[256];
shared float s_area[256];
shared float s_sq[256];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int bin = int(gl_WorkGroupID.x);
    ivec4 r = cluster_ranges[u_cluster];
    vec4 bp = vec4(0.0);
    float ba = 0.0, sq = 0.0;
    for (int q = r.z; q < r.z + r.w; ++q) {
        ivec2 run = cluster_runs[q];
        for (int i = int(lid); i < run.y; i += 256) {
            int e = run.x + i;
            vec4 pa = elem_pos_area(elems[e]);
            vec3 d = pa.xyz - u_bin_origin;
            ivec2 cell = clamp(ivec2(floor(vec2(dot(d, u_bin_u), dot(d, u_bin_v)) * float(u_bins))), 0, u_bins - 1);
            if (cell.x + cell.y * u_bins != bin) continue;
            float w = luminance(residual[e].rgb * pa.w);
            bp += vec4(pa.xyz * w, w);
            ba += pa.w;
            if (pa.w > 0.0) sq += w * w / pa.w;
        }
    }
    s_p[lid] = bp;
    s_area[lid] = ba;
    s_sq[lid] = sq;
    barrier();
    for (uint s = 128u; s > 0u; s >>= 1u) {
        if (lid < s) {
            s_p[lid] += s_p[lid + s];
            s_area[lid] += s_area[lid + s];
            s_sq[lid] += s_sq[lid + s];
        }
        barrier();
    }
    if (lid == 0u) {
        sub_discs[bin] = s_p[0].w > 0.0 ? vec4(s_p[0].xyz / s_p[0].w, s_p[0].w) : vec4(0.0);
        float spread = s_sq[0] > 0.0 ? min(s_area[0], s_p[0].w * s_p[0].w / s_sq[0]) : s_area[0];
        sub_discs[16 + bin] = vec4(spread, 0.0, 0.0, 0.0);
    }
}
