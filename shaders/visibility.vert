#version 450 core
// Scene seen from the shooter: stereographic hemisphere (or orthographic) depth map.
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
uniform vec3 u_origin;
uniform mat3 u_frame_t;   // rows: tangent, bitangent, normal of the shooter
uniform vec2 u_near_far;
uniform int u_mode;
uniform vec3 u_ortho_scale;
out float gl_ClipDistance[1];
void main() {
    vec3 p = tris[gl_VertexID / 3].p[gl_VertexID % 3].xyz;
    gl_Position = visibility_clip(p, u_origin, u_frame_t, u_near_far, u_mode, u_ortho_scale);
    // Triangles behind the shooter's plane are clipped at the plane (paper: culled); the
    // plane distance is linear in p, so clipping matches the receivers' back projection.
    gl_ClipDistance[0] = (u_mode == MODE_DIRECTIONAL) ? 1.0 : (u_frame_t * (p - u_origin)).z;
}
