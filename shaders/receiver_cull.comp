#version 450 core
// Receiver hierarchy, pass 0 (issue 10): lists the coarse receivers an element shot can
// reach, so that gather.comp runs over those alone. Without COARSE_RECEIVERS it lists the fine elements
// of a per-texel shot (direct light from emissive triangles, and every shot without the
// hierarchy) the same way: no factors
// written, no near test. A short program on purpose: a software rasteriser runs every
// instruction of a shader for every lane, so receivers behind the shooter or facing away
// from it (about half of a closed room) cost a full gather each when gather.comp rejects
// them itself. Exact: it drops only receivers to which gather.comp would give a zero form
// factor. Writes 0 for every dropped receiver and -1 for those too near the shooter for one
// value per block (coarse_near.comp).
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 14) readonly buffer TriCluster { int tri_cluster[]; };
layout(std430, binding = 15) writeonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 17) buffer List { uint list_count; uint list_pad[3]; int list[]; };
uniform int u_elem_count;
uniform int u_skip_tri;
uniform int u_skip_cluster;
uniform float u_near_coarse;
uniform float u_polygon_range;
uniform vec3 u_block_poly[8];   // offsets from u_block_poly_origin (gather.comp)
uniform vec3 u_block_poly_origin;
uniform int u_block_poly_count;
uniform int u_sub_discs;   // a cluster's sub-discs: near receivers keep whatever their horizon
// Compiled per kind of shot (Engine::m_receiver_culls): COARSE_RECEIVERS lists coarse receivers
// (else fine elements), PROFILE tests an emission profile; the others leave that code out,
// which llvmpipe would pay for in every invocation (shaders/gather.comp's head).
#ifdef COARSE_RECEIVERS
const bool k_fine = false;
#else
const bool k_fine = true;
#endif
uniform int u_mask;         // the shot's emission profile (gather.comp): its zeros are dropped
uniform vec3 u_mask_axis;
uniform vec3 u_mask_shape;

// Whether a coarse receiver (centroid and area pa, squared distance d2 from the shooter's
// origin, height above the shooter's plane) is too near for one value per block: within 4
// block edges of the origin, or of the shooter's surface - a disc of its area around the
// origin. The origin alone missed a box's foot on a large floor cluster (its origin ~0.5 m
// off): the box sides' lowest tenth read 4.9% RMS off the per-texel gather at the fixed
// level, 5.8% one level coarser; 2.6 / 2.9% with the surface (tests/python/
// test_receiver_world_size.py).
bool too_near(vec4 pa, float d2, float height) {
    float near2 = u_near_coarse * pa.w;
    if (!(pa.w > 0.0) || d2 < near2) return true;
    if (height * height >= near2) return false;
    float reach = sqrt(sv.area / 3.14159265358979) + sqrt(near2);  // the disc's radius + 4 edges
    return d2 - height * height < reach * reach;
}

// The shooter's own triangle, or a member of a cluster shot's own cluster: receives nothing.
bool skipped(int tri) { return tri == u_skip_tri || (u_skip_cluster >= 0 && tri_cluster[tri] == u_skip_cluster); }

// Whether gather.comp could give receiver c a non-zero form factor (and, coarse, its factor
// reset: 0, or -1 when it is too near the shooter for one value per block).
bool reaches(int c) {
    vec4 pa = elem_pos_area(elems[c]);
    vec3 nt = elem_normal(elems[c]);
    if (!k_fine) coarse_ff[c] = 0.0;
    if (sv.valid == 0.0) return false;  // a cluster with nothing to shoot
    int tri = int(elems[c].tri);
    if (skipped(tri)) return false;
    vec3 v = sv.origin - pa.xyz;
    float d2 = dot(v, v);
    if (!k_fine && too_near(pa, d2, dot(sv.normal, -v))) {
        coarse_ff[c] = -1.0;
        return false;
    }
    if (d2 <= 0.0 || dot(sv.normal, v) >= 0.0) return false;  // behind the shooter
    // Outside a spot lamp's cone or an area lamp's Spread: gather.comp's factor times 0. A
    // headlight's 50-degree cone holds ~1/10 of what is in front of its sphere's faces.
#ifdef PROFILE
    if (u_mask == 1 && !(spot_mask(u_mask_shape, u_mask_axis, -v * inversesqrt(d2)) > 0.0)) return false;
    if (u_mask == 2 && !(spread_mask(u_mask_shape, -dot(sv.normal, v) * inversesqrt(d2)) > 0.0)) return false;
#endif
    bool near = d2 < u_polygon_range * sv.area;
    if (near && u_sub_discs > 0) return true;  // each sub-disc has its own centre: no horizon test
    if (near && u_block_poly_count >= 3) {
        // Polygon form factor: zero when the whole block is below the horizon. Each lane leaves
        // at its first vertex above it, and the loop with the last lane (llvmpipe runs a
        // loop for every lane while any is in it): an or over all vertices kept every lane for
        // all of them (the street at Balanced: its reflected blocks' culls 14.6 -> 11.8 s).
        vec3 vp = u_block_poly_origin - pa.xyz;
        for (int i = 0; i < u_block_poly_count; ++i)
            if (dot(nt, vp + u_block_poly[i]) > 0.0) return true;
        return false;
    }
    return dot(nt, v) > 0.0;  // disc form factor: zero when the shooter's centre is below the horizon
}

// One global atomic per workgroup, not per receiver: llvmpipe runs each lane's atomic in
// turn, and the list keeps the receivers' own order within a workgroup (the gather then
// reads the elements nearly in sequence). With SUBGROUP_LISTS (gpu/shader_library.h
// subgroup_list_defines) one per subgroup instead, from a ballot of the lanes kept, in
// their order: no barrier, which llvmpipe makes a coroutine switch of every 8-lane batch of
// the workgroup (the street at Balanced: its reflected blocks' culls 11.8 -> 9.9 s).
shared uint s_count;
shared uint s_base;

#ifdef SUBGROUP_LISTS
// The list slot of this lane, kept or not (one atomic add by the subgroup's first lane).
uint subgroup_slot(bool keep) {
    uint64_t votes = ballotARB(keep);
    uvec2 all = unpackUint2x32(votes), below = unpackUint2x32(votes & gl_SubGroupLtMaskARB);
    uint n = uint(bitCount(all.x) + bitCount(all.y));
    uint base = 0u;
    if (n > 0u && gl_SubGroupInvocationARB == readFirstInvocationARB(gl_SubGroupInvocationARB))
        base = atomicAdd(list_count, n);
    return readFirstInvocationARB(base) + uint(bitCount(below.x) + bitCount(below.y));
}
#endif

#ifdef ANY_BLOCK
// All blocks of one emissive triangle without an emission profile share one list
// (Engine::shoot_triangle): the elements any of its blocks could reach, in front of that
// block's plane and above their horizon from its centre, or within its polygon range (whose
// outline may rise above the horizon where its centre does not). A superset of each block's
// own list, so each block's gather keeps what it would keep with its own; gather.comp gives
// the others a zero factor, as it would without a list. One pass per triangle, not per block.
layout(std430, binding = 28) readonly buffer BlockPlanes { vec4 block_planes[]; };  // per block: centre, area; normal
uniform int u_blocks;
bool reaches_any(int c) {
    int tri = int(elems[c].tri);
    if (skipped(tri)) return false;
    vec3 p = elem_pos(elems[c]), nt = elem_normal(elems[c]);
    for (int k = 0; k < u_blocks; ++k) {
        vec4 o = block_planes[2 * k];
        vec3 v = o.xyz - p;
        float d2 = dot(v, v);
        if (d2 <= 0.0 || dot(block_planes[2 * k + 1].xyz, v) >= 0.0) continue;  // behind this block
        if (d2 < u_polygon_range * o.w || dot(nt, v) > 0.0) return true;
    }
    return false;
}
#endif

#ifndef BY_COARSE
void main() {
    int c = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
#ifdef ANY_BLOCK
    bool keep = c < u_elem_count && reaches_any(c);
#else
    bool keep = c < u_elem_count && reaches(c);
#endif
#ifdef SUBGROUP_LISTS
    uint at = subgroup_slot(keep);
    if (keep) list[at] = c;
#else
    if (gl_LocalInvocationIndex == 0u) s_count = 0u;
    barrier();
    uint slot = keep ? atomicAdd(s_count, 1u) : 0u;
    barrier();
    if (gl_LocalInvocationIndex == 0u) s_base = atomicAdd(list_count, s_count);
    barrier();
    if (keep) list[s_base + slot] = c;
#endif
}
#else
// A per-texel shot's list with the receiver hierarchy, for shots with an emission profile
// (Engine::list_reachable_by_blocks): one invocation per coarse receiver. A block whose
// bounding sphere (atlas/coarse_receivers.h radius: it holds every element of the block)
// lies wholly behind the shooter's plane, or outside its cone, lists none of its elements
// and reads none; the others test each element as above (k_fine). As exact as the
// per-element pass: the elements a block keeps are the ones reaches() keeps, and the tests
// keep a margin.
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };
layout(std430, binding = 21) readonly buffer Coarse { Elem coarse[]; };
layout(std430, binding = 27) readonly buffer CoarseRadius { float coarse_radius[]; };
uniform int u_coarse_count;

// Whether a sphere of radius r at w (from the shooter's origin) reaches into the cone of
// cosine cos_outer about the unit axis: its nearest direction to the axis, theta - alpha
// (alpha = asin(r / |w|) its angular radius), inside the cone, with a margin of 1e-4.
bool sphere_meets_cone(vec3 w, float r, vec3 axis, float cos_outer) {
    float l = length(w);
    if (l <= r) return true;
    float c = dot(w, axis) / l, s = sqrt(max(0.0, 1.0 - c * c));
    float sa = r / l, ca = sqrt(max(0.0, 1.0 - sa * sa));
    if (c >= ca) return true;  // theta <= alpha: the axis passes through the sphere
    return c * ca + s * sa > cos_outer - 1e-4;  // cos(theta - alpha)
}

bool block_may_reach(int c) {
    if (sv.valid == 0.0) return false;
    int tri = int(coarse[c].tri);  // a block's elements share its triangle
    if (skipped(tri)) return false;
    float r = coarse_radius[c];
    if (isinf(r)) return true;
    vec3 w = elem_pos(coarse[c]) - sv.origin;
    r += 1e-6 * length(w);  // float rounding of the elements' offsets
    if (dot(sv.normal, w) <= -r) return false;  // every element behind the shooter's plane
    if (u_mask == 1) return sphere_meets_cone(w, r, u_mask_axis, u_mask_shape.x);
    // Spread: zero from the angle a = atan(tan a) to the shooter's normal on (spread_mask).
    if (u_mask == 2) return sphere_meets_cone(w, r, sv.normal, inversesqrt(1.0 + u_mask_shape.x * u_mask_shape.x));
    return true;
}

void main() {
    int c = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (gl_LocalInvocationIndex == 0u) s_count = 0u;
    barrier();
    ivec2 range = ivec2(0);
    if (c < u_coarse_count && block_may_reach(c)) range = coarse_ranges[c];
    // The first 32 elements by a mask of those kept; a larger block (none at the receiver
    // levels in use: 16 elements at most) lists the rest untested, which gather.comp rejects.
    uint kept = 0u;
    for (int m = 0; m < min(range.y, 32); ++m)
        if (reaches(coarse_members[range.x + m])) kept |= 1u << uint(m);
    uint n = uint(bitCount(kept)) + uint(max(range.y - 32, 0));
    uint slot = n > 0u ? atomicAdd(s_count, n) : 0u;
    barrier();
    if (gl_LocalInvocationIndex == 0u) s_base = atomicAdd(list_count, s_count);
    barrier();
    uint at = s_base + slot;
    for (int m = 0; m < range.y; ++m)
        if (m >= 32 || (kept & (1u << uint(m))) != 0u) list[at++] = coarse_members[range.x + m];
}
#endif
