#version 450 core
// Substructuring (paper 3, after Coombe et al.): the shooter triangle's residual, position
// and normal averaged over 2^k x 2^k texel blocks (mip level k); one shooter element per
// block with occupied texels. The shooter's residual is zeroed here: its own elements are
// coplanar and receive nothing from it, so zeroing before shooting changes nothing.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 7) writeonly buffer Shooters { Shooter shooters[]; };
uniform int u_tri;
uniform int u_level;
shared vec4 s_a[64];
shared vec4 s_b[64];
shared vec4 s_c[64];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int block = int(gl_WorkGroupID.x);
    Tri t = tris[u_tri];
    int per_row = max(t.info.w >> u_level, 1);
    ivec2 b = ivec2(block % per_row, block / per_row);
    vec4 a = vec4(0.0), n = vec4(0.0), pw = vec4(0.0);
    for (int i = int(lid); i < t.info.y; i += 64) {
        int e = t.info.x + i;
        Elem el = elems[e];
        ivec2 local = elem_texel(el) - t.tile.xy;
        if ((local >> u_level) != b) continue;
        float area = elem_area(el);
        a += vec4(elem_pos(el) * area, area);
        n += vec4(elem_normal(el) * area, 1.0);
        pw.rgb += residual[e].rgb * area;
        residual[e].rgb = vec3(0.0);  // w is the area
    }
    s_a[lid] = a;
    s_b[lid] = n;
    s_c[lid] = pw;
    barrier();
    for (uint s = 32u; s > 0u; s >>= 1u) {
        if (lid < s) {
            s_a[lid] += s_a[lid + s];
            s_b[lid] += s_b[lid + s];
            s_c[lid] += s_c[lid + s];
        }
        barrier();
    }
    if (lid == 0u) {
        float area = s_a[0].w;
        Shooter sh;
        sh.pos_area = area > 0.0 ? vec4(s_a[0].xyz / area, area) : vec4(0.0);
        float len = length(s_b[0].xyz);
        // w: the length of the area-weighted normal sum, so that sibling blocks merge exactly
        // (gpu/shooters.cpp).
        sh.normal = vec4(len > 0.0 ? s_b[0].xyz / len : vec3(0.0), len);
        sh.power = vec4(s_c[0].rgb, luminance(s_c[0].rgb));
        // Its corner texel: the gather's exact form factor integrates the block's outline.
        sh.block = vec4(vec2(t.tile.xy + (b << u_level)), 0.0, 0.0);
        shooters[block] = sh;
    }
}
