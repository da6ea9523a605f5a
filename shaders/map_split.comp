#version 450 core
// Which occluding triangles a visibility map draws with the tessellation stages, per view
// (issue 10). From a shooter most triangles of a large scene are small and far, every edge
// within MAX_EDGE_ANGLE: the tessellation control shader gives them level 1 (one triangle,
// the same as no tessellation), yet llvmpipe runs its control, tessellator and evaluation
// stages for each of them on one thread. Those go to the plain list (visibility_plain.vert),
// the rest to the tessellated one (visibility.tesc's levels, from the same edge_level);
// triangles the control shader would drop (below the horizon) go to neither. A shared edge
// gets the same level from both its triangles, so a plain triangle's neighbours meet it
// with the same straight chord and the map stays watertight.
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
// Two glDrawElementsIndirect commands (count, instances, first index, base vertex, base
// instance), padding to 8 words, then the index lists (each list's first index is fixed by
// the CPU; only the counts are written here).
layout(std430, binding = 31) buffer Lists { uint plain_cmd[5]; uint tess_cmd[5]; uint pad[6]; uint indices[]; };
uniform int u_first;      // this run of occluding triangles (OccluderRuns)
uniform int u_tri_count;
uniform int u_mode;
uniform bool u_light_shot;

// 0: not drawn, 1: plain, 2: tessellated (visibility.tesc: the same levels and discard).
int kind(int t) {
    if (sv.valid == 0.0) return 0;  // a cluster with nothing to shoot: an empty map
    if (u_mode == MODE_DIRECTIONAL) return 1;
    vec3 w[3];
    float top, bottom;
    view_directions(tris[t].p[0].xyz, tris[t].p[1].xyz, tris[t].p[2].xyz, sv.origin, sv.frame_t, w, top, bottom);
    if (top < HORIZON_SINE) return 0;
    // A lamp's triangle crossing its plane: visibility.tese moves the points behind it.
    if (u_light_shot && bottom < 0.0) return 2;
    float level = max(max(edge_level(w[1], w[2]), edge_level(w[2], w[0])), edge_level(w[0], w[1]));
    return level > 1.0 ? 2 : 1;
}

shared uint s_count[2];
shared uint s_base[2];
void main() {
    int i = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    int t = u_first + i;
    if (gl_LocalInvocationIndex < 2u) s_count[gl_LocalInvocationIndex] = 0u;
    barrier();
    int k = i < u_tri_count ? kind(t) : 0;
    uint slot = k > 0 ? atomicAdd(s_count[k - 1], 3u) : 0u;
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        s_base[0] = atomicAdd(plain_cmd[0], s_count[0]);
        s_base[1] = atomicAdd(tess_cmd[0], s_count[1]);
    }
    barrier();
    if (k > 0) {
        uint at = (k == 1 ? plain_cmd[2] + s_base[0] : tess_cmd[2] + s_base[1]) + slot - 16u;  // k_map_list_header
        indices[at] = uint(3 * t);
        indices[at + 1u] = uint(3 * t + 1);
        indices[at + 2u] = uint(3 * t + 2);
    }
}
