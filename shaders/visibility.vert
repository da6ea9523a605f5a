#version 450 core
// Scene seen from the shooter, stage 1: world positions of the triangle corners; the
// tessellation stages project them (visibility.tesc / visibility.tese).
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
out vec3 v_world;
flat out int v_tri;  // the triangle's index, written beside the depth (visibility.frag)
void main() {
    v_world = tris[gl_VertexID / 3].p[gl_VertexID % 3].xyz;
    v_tri = gl_VertexID / 3;
}
