#version 450 core
// Scene seen from the shooter, last geometry stage: every generated vertex projected
// stereographically (or orthographically) with the paper's linear depth.
layout(triangles, equal_spacing, ccw) in;
in vec3 c_world[];
in int c_tri[];
uniform vec2 u_near_far;
uniform int u_mode;
uniform vec3 u_ortho_scale;
uniform bool u_light_shot;  // lamps: see below; element shots keep the clip (10% of their map time)
out float gl_ClipDistance[1];
out vec3 t_world;
flat out vec3 t_normal;  // geometric normal of the patch (right-hand winding)
flat out vec4 t_plane;   // its plane in the shooter frame: n.v = w (plane_depth)
flat out int t_tri;
void main() {
    vec3 p = gl_TessCoord.x * c_world[0] + gl_TessCoord.y * c_world[1] + gl_TessCoord.z * c_world[2];
    t_normal = cross(c_world[1] - c_world[0], c_world[2] - c_world[0]);
    if (u_light_shot && u_mode != MODE_DIRECTIONAL) {
        // A point behind the shooter's plane moves within its triangle's plane, straight
        // across to the line where that plane meets the shooter's (the horizon circle). The
        // clip plane would cut each sub-triangle crossing it along a line interpolated in
        // clip space, where w is not linear: a fan's spokes, as long as the triangle, then end
        // well inside the circle and leave holes where the triangle is (a wall 0.3 m from a
        // lamp let it light the room behind within a few degrees of its height).
        vec3 up = vec3(0.0, 0.0, 1.0) * sv.frame_t;                     // the frame's normal, world
        vec3 g = up - t_normal * (dot(up, t_normal) / max(dot(t_normal, t_normal), 1e-30));
        float below = dot(up, p - sv.origin);
        if (below < 0.0 && dot(g, g) > 1e-12) p -= g * (below / dot(g, g));
    }
    t_world = p;
    t_tri = c_tri[0];
    t_plane = vec4(sv.frame_t * t_normal, dot(t_normal, c_world[0] - sv.origin));
    gl_Position = visibility_clip(p, sv.origin, sv.frame_t, u_near_far, u_mode, u_ortho_scale);
    // Triangles behind the shooter's plane are clipped at the plane (paper: culled).
    // (Only what stays behind is clipped: a triangle parallel to the shooter's plane.)
    gl_ClipDistance[0] = (u_mode == MODE_DIRECTIONAL) ? 1.0 : (sv.frame_t * (p - sv.origin)).z + 1e-6 * length(p - sv.origin);
}
