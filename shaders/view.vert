#version 450 core
// Preview render: the baked atlas on the scene from a pinhole camera.
layout(std430, binding = 0) readonly buffer Corners { vec4 corners[]; };  // pos xyz, u; then v
uniform mat4 u_view_proj;
out vec2 v_uv;
void main() {
    vec4 a = corners[2 * gl_VertexID], b = corners[2 * gl_VertexID + 1];
    v_uv = vec2(a.w, b.x);
    gl_Position = u_view_proj * vec4(a.xyz, 1.0);
}
