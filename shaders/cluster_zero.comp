#version 450 core
// The last pass of a cluster shot: its members' unshot radiosity is zeroed, now that it is
// shot, unless shot_scale.comp found the shot point inside an object and undid the shot
// (it then applied nothing, and the cluster keeps its power for a shot from its brightest
// member). The gather skips the cluster's own receivers, so zeroing here, after the apply,
// is what zeroing before the map (as shooter_build.comp does for a triangle) would give.
layout(local_size_x = 256) in;
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 12) readonly buffer ClusterRuns { ivec2 cluster_runs[]; };  // .z, .w of a range: its runs
layout(std430, binding = 25) readonly buffer ClusterFlags { uint undo; };
uniform int u_cluster;
void main() {
    if (undo != 0u) return;
    ivec4 r = cluster_ranges[u_cluster];
    for (int q = r.z; q < r.z + r.w; ++q) {
        ivec2 run = cluster_runs[q];
        for (int i = int(gl_LocalInvocationID.x); i < run.y; i += 256) residual[run.x + i].rgb = vec3(0.0);  // w is the area
    }
}
