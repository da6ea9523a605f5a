#version 450 core
// After a reflected shot: how much of the shooter's hemisphere the scene covers (the
// cosine-weighted covered share of its visibility map, from shot_scale.comp) becomes the
// shooter triangle's capture, or every member's of a cluster shot. Selection weighs unshot
// power by it (select_triangles*.comp): light a surface will reflect into an empty sky is
// not light still to distribute, so the ground and roof of an open scene stop outranking
// the interior they barely light, and "shot fraction" means power that lands somewhere.
layout(local_size_x = 64) in;
layout(std430, binding = 10) readonly buffer ClusterTris { int cluster_tris[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 22) readonly buffer Scale { float shot_scale; float covered; };
layout(std430, binding = 24) writeonly buffer Capture { float capture[]; };
uniform int u_tri;      // >= 0: one triangle shot
uniform int u_cluster;  // >= 0: a cluster shot
void main() {
    // Never quite 0: a surface seen as open by one coarse map keeps a little weight.
    float c = clamp(covered, 0.02, 1.0);
    if (u_tri >= 0) {
        if (gl_GlobalInvocationID.x == 0u) capture[u_tri] = c;
        return;
    }
    ivec4 r = cluster_ranges[u_cluster];
    for (int i = int(gl_LocalInvocationID.x); i < r.y; i += 64) capture[cluster_tris[r.x + i]] = c;
}
