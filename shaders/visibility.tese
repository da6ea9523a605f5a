#version 450 core
// Scene seen from the shooter, last geometry stage: every generated vertex projected
// stereographically (or orthographically) with the paper's linear depth.
layout(triangles, equal_spacing, ccw) in;
in vec3 c_world[];
uniform vec3 u_origin;
uniform mat3 u_frame_t;
uniform vec2 u_near_far;
uniform int u_mode;
uniform vec3 u_ortho_scale;
out float gl_ClipDistance[1];
out vec3 t_world;
flat out vec3 t_normal;  // geometric normal of the patch (right-hand winding)
flat out vec4 t_plane;   // its plane in the shooter frame: n.v = w (plane_depth)
void main() {
    vec3 p = gl_TessCoord.x * c_world[0] + gl_TessCoord.y * c_world[1] + gl_TessCoord.z * c_world[2];
    t_world = p;
    t_normal = cross(c_world[1] - c_world[0], c_world[2] - c_world[0]);
    t_plane = vec4(u_frame_t * t_normal, dot(t_normal, c_world[0] - u_origin));
    gl_Position = visibility_clip(p, u_origin, u_frame_t, u_near_far, u_mode, u_ortho_scale);
    // Triangles behind the shooter's plane are clipped at the plane (paper: culled).
    gl_ClipDistance[0] = (u_mode == MODE_DIRECTIONAL) ? 1.0 : (u_frame_t * (p - u_origin)).z;
}
