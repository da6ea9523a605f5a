#version 450 core
// Scene seen from the shooter: stereographic hemisphere (or orthographic) depth map.
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
uniform vec3 u_origin;
uniform mat3 u_frame_t;   // rows: tangent, bitangent, normal of the shooter
uniform vec2 u_near_far;
uniform int u_mode;
uniform vec3 u_ortho_scale;
out float gl_ClipDistance[1];

// Sine of the elevation below which a whole triangle counts as lying in the shooter's
// plane. Only vertices are projected (paper 3), so a triangle in that plane would be drawn
// as the polygon spanned by its vertices on the horizon circle, covering the middle of the
// map: such triangles (the shooter's own and its coplanar neighbours) see nothing and are
// dropped instead.
const float HORIZON_SINE = 0.004;

void main() {
    Tri t = tris[gl_VertexID / 3];
    vec3 p = t.p[gl_VertexID % 3].xyz;
    gl_Position = visibility_clip(p, u_origin, u_frame_t, u_near_far, u_mode, u_ortho_scale);
    if (u_mode == MODE_DIRECTIONAL) {
        gl_ClipDistance[0] = 1.0;
        return;
    }
    float top = -1.0;
    for (int k = 0; k < 3; ++k) {
        vec3 v = u_frame_t * (t.p[k].xyz - u_origin);
        top = max(top, v.z / max(length(v), 1e-30));
    }
    // Triangles behind the shooter's plane are clipped at the plane (paper: culled); the
    // plane distance is linear in p, so clipping matches the receivers' back projection.
    gl_ClipDistance[0] = top < HORIZON_SINE ? -1.0 : (u_frame_t * (p - u_origin)).z;
}
