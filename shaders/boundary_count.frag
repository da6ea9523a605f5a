#version 450 core
// Shadow-boundary detection (paper 4) in one draw: every fragment of every triangle counts
// towards its n_r, and the visible ones towards its n_v: at or in front of the occluders'
// depth pre-pass within the gather's own tolerance (gather.comp passes), or where the
// nearest occluder lies in the fragment's own plane, which cannot shadow it. An exact
// LEQUAL test alone counted the far half of a plane 4 m beside a lamp 0.5 m above it as 7%
// hidden (near a hemisphere map's horizon, where a tessellated patch's depth is its
// interpolation, the two coplanar triangles' depths differ where they meet), and that
// shadow, which no shot casts, refined it. The paper counts
// both with two occlusion queries per triangle; one draw and one read-back of the counts
// replace 2 draws and 2 query results per triangle (gpu/subdivision.cpp).
// From an area light (u_light_extent > 0, its size across) a hidden fragment also gives the
// width of the penumbra it lies in, extent × (receiver − occluder) / occluder distance, and
// each triangle keeps its narrowest: a penumbra many texels wide is already resolved.
flat in vec3 t_normal;
flat in vec4 t_plane;
flat in int t_tri;
in vec3 t_world;
uniform vec2 u_near_far;
uniform int u_mode;
uniform int u_vis_res;
uniform float u_depth_tol;  // Settings::depth_tolerance, in the map's [0, 1] depth
uniform float u_light_extent;  // metres; 0: a point or parallel light (no penumbra measured)
uniform vec3 u_view_origin;
layout(binding = 0) uniform sampler2D u_depth;  // the occluders' pre-pass
layout(binding = 1) uniform isampler2D u_nearest;  // and its nearest triangle (-1: none)
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 31) buffer Counts { uint counts[]; };  // n_r, n_v, narrowest penumbra (float bits)
void main() {
    const ivec2 q = ivec2(gl_FragCoord.xy);
    // Stored depth is clamped to [0, 1] (GL_DEPTH_CLAMP), so compare the clamped value.
    const float d = clamp(map_fragment_depth(u_mode, q, u_vis_res, t_plane, u_near_far, gl_FragCoord.z), 0.0, 1.0);
    atomicAdd(counts[3 * t_tri], 1u);
    bool visible = d <= texelFetch(u_depth, q, 0).r + u_depth_tol;
    const int o = texelFetch(u_nearest, q, 0).r;
    if (!visible && o >= 0) {
        const vec3 a = tris[t_tri].p[0].xyz, n = normalize(cross(tris[t_tri].p[1].xyz - a, tris[t_tri].p[2].xyz - a));
        const float tol = u_depth_tol * (u_near_far.y - u_near_far.x);  // metres
        visible = abs(dot(n, tris[o].p[0].xyz - a)) <= tol && abs(dot(n, tris[o].p[1].xyz - a)) <= tol &&
                  abs(dot(n, tris[o].p[2].xyz - a)) <= tol;
        if (!visible && u_light_extent > 0.0) {
            // The occluder's distance along the ray to the fragment: its plane's crossing.
            const vec3 oa = tris[o].p[0].xyz;
            const vec3 on = cross(tris[o].p[1].xyz - oa, tris[o].p[2].xyz - oa);
            const vec3 ray = t_world - u_view_origin;
            const float d_r = length(ray);
            const float cross_at = dot(on, ray);
            const float d_o = abs(cross_at) > 1e-30 ? d_r * dot(on, oa - u_view_origin) / cross_at : 0.0;
            if (d_o > 0.0 && d_o < d_r)
                atomicMin(counts[3 * t_tri + 2], floatBitsToUint(u_light_extent * (d_r - d_o) / d_o));
        }
    }
    if (visible) atomicAdd(counts[3 * t_tri + 1], 1u);
}
