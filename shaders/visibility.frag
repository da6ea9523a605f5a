#version 450 core
// Depth: the exact distance along the texel's centre ray to the triangle's plane
// (exact_depth, common.glsl), not the rasteriser's interpolation across a tessellated
// patch, which is off by up to ~0.2% of the distance. The colour says whether that surface
// turns its front (receiving) side to the shooter: energy reaching a back face is absorbed,
// so only front faces count towards the coverage a shot is normalised to (shot_sum.comp).
// Back faces write 0.4 (below the 0.5 a front face is told by): a shot point whose map shows
// mostly back faces lies inside a closed object (Engine::shoot_cluster).
flat in vec4 t_plane;
flat in int t_tri;
uniform vec2 u_near_far;
uniform int u_mode;
uniform int u_vis_res;
layout(location = 0) out float o_front;
// Which triangle is nearest (lamp and sun maps only: VisibilityPass::render with ids): the
// receivers' test of the one they may stand behind (gather.comp ray_blocked).
layout(location = 1) out int o_tri;
void main() {
    o_tri = t_tri;
    // Front: the shooter on the normal's side of the plane, dot(n, origin - a) > 0, which is
    // -t_plane.w. No per-fragment position: every output of the vertex stages is set up per
    // triangle by the rasteriser, and at 198 k triangles a map is that set-up.
    o_front = t_plane.w < 0.0 ? 1.0 : 0.4;
    gl_FragDepth = map_fragment_depth(u_mode, ivec2(gl_FragCoord.xy), u_vis_res, t_plane, u_near_far, gl_FragCoord.z);
}
