#version 450 core
// A shot's ShotView (common.glsl) from its shooter, written here rather than read back and
// uploaded: the map, the cull, the gather and the apply that follow take it from the GPU
// (issue 10, a loop that does not stall on read-backs). A cluster shot's shooter comes from
// cluster_build.comp, and a cluster once found to shoot from inside an object
// (shot_scale.comp) shoots from its brightest member from then on (shooters[1]);
// u_cluster -1: a triangle's one block (shooter_build.comp, Engine::shoot_one_block).
layout(local_size_x = 1) in;
layout(std430, binding = 7) readonly buffer Shooters { Shooter shooters[]; };
layout(std430, binding = 25) readonly buffer ClusterFlags { uint undo; uint buried; uint flags_pad[2]; uint moved[]; };
layout(std430, binding = 26) writeonly buffer ShotViewOut { ShotView sv_out; };
uniform int u_cluster;
void main() {
    Shooter s = shooters[u_cluster >= 0 && moved[u_cluster] != 0u ? 1 : 0];
    vec3 n = s.normal.xyz;
    bool valid = s.pos_area.w > 0.0 && s.power.w > 0.0 && dot(n, n) > 0.0;
    ShotView v;
    v.origin = s.pos_area.xyz;
    v.valid = valid ? 1.0 : 0.0;
    v.frame_t = valid ? frame_from_normal(n) : mat3(1.0);
    v.normal = n;
    v.area = valid ? s.pos_area.w : 0.0;
    v.radiosity = valid ? s.power.rgb / s.pos_area.w : vec3(0.0);
    v.sub_norm = valid ? s.pos_area.w / s.power.w : 0.0;
    sv_out = v;
}
