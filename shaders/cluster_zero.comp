#version 450 core
// The last pass of a cluster shot: its members' unshot radiosity is zeroed, now that it is
// shot, unless shot_scale.comp found the shot point inside an object and undid the shot
// (it then applied nothing, and the cluster keeps its power for a shot from its brightest
// member). The gather skips the cluster's own receivers, so zeroing here, after the apply,
// is what zeroing before the map (as shooter_build.comp does for a triangle) would give.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 10) readonly buffer ClusterTris { int cluster_tris[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 25) readonly buffer ClusterFlags { uint undo; };
uniform int u_cluster;
void main() {
    if (undo != 0u) return;
    ivec4 r = cluster_ranges[u_cluster];
    for (int k = 0; k < r.y; ++k) {
        ivec4 info = tris[cluster_tris[r.x + k]].info;
        for (int i = int(gl_LocalInvocationID.x); i < info.y; i += 256) residual[info.x + i].rgb = vec3(0.0);  // w is the area
    }
}
