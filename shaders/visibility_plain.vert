#version 450 core
// Scene seen from the shooter without tessellation (map_split.comp's plain list): each
// corner projected as visibility.tese projects the corners of a level-1 patch, with the
// same outputs, for visibility.frag.
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
uniform vec2 u_near_far;
uniform int u_mode;
uniform vec3 u_ortho_scale;
out float gl_ClipDistance[1];
flat out vec4 t_plane;
flat out int t_tri;
void main() {
    int tri = gl_VertexID / 3;
    vec3 a = tris[tri].p[0].xyz, b = tris[tri].p[1].xyz, c = tris[tri].p[2].xyz;
    vec3 p = tris[tri].p[gl_VertexID % 3].xyz;
    vec3 normal = cross(b - a, c - a);
    t_tri = tri;
    t_plane = vec4(sv.frame_t * normal, dot(normal, a - sv.origin));
    gl_Position = visibility_clip(p, sv.origin, sv.frame_t, u_near_far, u_mode, u_ortho_scale);
    gl_ClipDistance[0] = (u_mode == MODE_DIRECTIONAL) ? 1.0 : (sv.frame_t * (p - sv.origin)).z + 1e-6 * length(p - sv.origin);
}
