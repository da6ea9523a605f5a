#version 450 core
// Receiver hierarchy (Engine::flush_coarse): each coarse receiver gives the light it holds
// (coarse_acc: gather.comp's u_accumulate, listed_apply.comp's COARSE_TO_ACC) to its fine
// elements, then holds none. The arithmetic of a per-shot apply (irradiance E, radiosity
// rho E), once for all the shots since the last flush: a deferred coarse shot used to walk
// the fine elements of every coarse receiver it reached, 19 of the 198 k-triangle room's
// 20 ms per shot (issue 10). Those the shots did not reach hold zero and touch nothing.
// BY_TRIANGLES: only the coarse receivers of one triangle (u_cluster < 0: u_tri) or of a
// cluster's member triangles, whose residual a shooter is about to read.
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 2) buffer CoarseAcc { vec4 coarse_acc[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };

void flush(int c) {
    vec3 irr = coarse_acc[c].rgb;
    if (!any(notEqual(irr, vec3(0.0)))) return;
    coarse_acc[c] = vec4(0.0);
    ivec2 r = coarse_ranges[c];
    for (int m = 0; m < r.y; ++m) {
        int e = coarse_members[r.x + m];
        residual[e].rgb += shooting_rho(elems[e]) * irr;
        irradiance[e].rgb += irr;
    }
}

#ifdef BY_TRIANGLES
layout(std430, binding = 6) readonly buffer TriCoarse { int tri_coarse[]; };  // first coarse receiver per triangle, + end
layout(std430, binding = 10) readonly buffer ClusterTris { int cluster_tris[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
uniform int u_cluster;
uniform int u_tri;
uniform int u_count;  // triangles: the cluster's, or 1
void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= u_count) return;
    int t = u_cluster >= 0 ? cluster_tris[cluster_ranges[u_cluster].x + i] : u_tri;
    for (int c = tri_coarse[t]; c < tri_coarse[t + 1]; ++c) flush(c);
}
#else
uniform int u_coarse_count;
void main() {
    int c = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (c >= u_coarse_count) return;
    flush(c);
}
#endif
