#version 450 core
// The stereographic projection maps straight edges to circular arcs, but the rasteriser
// joins projected vertices with straight lines (the paper's projection errors: triangles
// spanning a large angle are drawn far from where they are). Each edge is split so that it
// spans at most MAX_EDGE_ANGLE as seen from the shooter (depth of a 7-degree chord is off
// by ~0.2%, inside the depth tolerance with the neighbour check); edges shared by two triangles get
// the same split (computed from the same two endpoints), so the map stays watertight.
layout(vertices = 3) out;
in vec3 v_world[];
out vec3 c_world[];
in int v_tri[];
out int c_tri[];
uniform int u_mode;
uniform bool u_light_shot;  // VisibilityPass::render with ids: lamps (visibility.tese)

// MAX_EDGE_ANGLE, HORIZON_SINE and edge_level are common.glsl's: map_split.comp decides with
// them which triangles need this stage at all.

void main() {
    c_world[gl_InvocationID] = v_world[gl_InvocationID];
    c_tri[gl_InvocationID] = v_tri[gl_InvocationID];
    if (gl_InvocationID != 0) return;
    if (u_mode == MODE_DIRECTIONAL) {  // orthographic: linear, nothing to split
        gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 1.0;
        // Coverage is decided by the boundary chords alone (depth is exact per texel,
    // visibility.frag), so the interior needs no grid: inner level 1 (the spec rounds it up
    // to one centre vertex) fans the split edges to the centre, 3L sub-triangles for edges
    // of L segments instead of ~L^2. Same maps (Cornell room 1.87% RMS either way), and the
    // vertex stages, which llvmpipe runs on one thread, were 80% of a 128-texel map.
    gl_TessLevelInner[0] = 1.0;
        return;
    }
    vec3 w[3];
    float top, bottom;
    view_directions(v_world[0], v_world[1], v_world[2], sv.origin, sv.frame_t, w, top, bottom);
    if (top < HORIZON_SINE) {
        gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 0.0;  // discard
        gl_TessLevelInner[0] = 0.0;
        return;
    }
    // Outer level i belongs to the edge opposite corner i.
    gl_TessLevelOuter[0] = edge_level(w[1], w[2]);
    gl_TessLevelOuter[1] = edge_level(w[2], w[0]);
    gl_TessLevelOuter[2] = edge_level(w[0], w[1]);
    // Coverage is decided by the boundary chords alone (depth is exact per texel,
    // visibility.frag), so the interior needs no grid: inner level 1 (the spec rounds it up
    // to one centre vertex) fans the split edges to the centre, 3L sub-triangles for edges
    // of L segments instead of ~L^2. Same maps (Cornell room 1.87% RMS either way), and the
    // vertex stages, which llvmpipe runs on one thread, were 80% of a 128-texel map.
    // Except, for a lamp, where the triangle crosses the shooter's plane: its points behind
    // move to the horizon (visibility.tese), and the fan's centre with them, whose spokes, as long as
    // the triangle and straight in the map, then miss much of it. A grid keeps every
    // sub-triangle within about one step of its true projection.
    gl_TessLevelInner[0] = u_light_shot && bottom < 0.0 ? max(max(gl_TessLevelOuter[0], gl_TessLevelOuter[1]), gl_TessLevelOuter[2]) : 1.0;
}
