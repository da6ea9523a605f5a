#version 450 core
// Depth: the exact distance along the texel's centre ray to the triangle's plane
// (plane_depth, common.glsl), not the rasteriser's interpolation across a tessellated
// patch, which is off by up to ~0.2% of the distance. The colour says whether that surface
// turns its front (receiving) side to the shooter: energy reaching a back face is absorbed,
// so only front faces count towards the coverage a shot is normalised to (shot_sum.comp).
in vec3 t_world;
flat in vec3 t_normal;
flat in vec4 t_plane;
uniform vec3 u_origin;
uniform vec2 u_near_far;
uniform int u_mode;
uniform int u_vis_res;
layout(location = 0) out float o_front;
void main() {
    o_front = dot(t_normal, u_origin - t_world) > 0.0 ? 1.0 : 0.0;
    float z = gl_FragCoord.z;
    if (u_mode != MODE_DIRECTIONAL) {  // orthographic depth is linear: already exact
        // The texel centre's screen point, as gather.comp computes it.
        vec2 s = (floor(gl_FragCoord.xy) + 0.5) / float(u_vis_res) * 2.0 - 1.0;
        float e = plane_depth(s, t_plane, u_near_far);
        // Grazing rays (the plane nearly contains them) fall back to the interpolation.
        if (e >= 0.0 && abs(e - z) < 0.01) z = e;
    }
    gl_FragDepth = z;
}
