#version 450 core
// One dispatch over every receiver element (DESIGN.md: the paper's per-triangle receiver
// renders batched): visibility against the shooter's depth map, then the energy transfer.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Tris { Tri tris[]; };
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 8) writeonly buffer ShotFactors { float shot_ff[]; };  // deferred shots
uniform bool u_deferred;   // element shots: store F only; shot_apply.comp adds it normalised
layout(std430, binding = 14) readonly buffer TriCluster { int tri_cluster[]; };
uniform int u_skip_cluster;   // a cluster shot's own members receive nothing (-1: none)
// Receiver hierarchy (atlas/coarse_receivers.h), element shots only. COARSE_PASS runs over
// the coarse receivers (bound as Elems) that receiver_cull.comp listed at binding 17, and
// stores each one's form factor with visibility; the cull marked those too near the shooter
// for one value per block, coarse_near.comp lists their fine elements, and the element
// program evaluates those as usual (u_use_list).
layout(std430, binding = 15) writeonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 17) readonly buffer NearList { uint near_count; uint near_pad[3]; int near_list[]; };
// Non-deferred coarse passes also add the light to coarse_acc, which Engine::flush_coarse
// hands to the fine elements where they are read (every block's and shot's light summed).
layout(std430, binding = 2) buffer CoarseAcc { vec4 coarse_acc[]; };
uniform bool u_accumulate;
uniform bool u_use_list;      // element shots: over the list at binding 17 (else every element)
// EMITTER_PROBE (Engine::emitter_casts_shadows): receivers the shot would reach, counted as
// visible or occluded; nothing is written.
layout(std430, binding = 23) buffer Probe { uint probe_lit; uint probe_occluded; };

uniform int u_elem_count;
uniform int u_mode;
uniform int u_skip_tri;       // the shooter's own triangle (coplanar: receives nothing)
uniform vec2 u_near_far;
uniform vec3 u_ortho_scale;
uniform sampler2D u_depth;
// One source, several programs (Engine::gather_program): the element shots' pass over
// fine elements (the default), COARSE_PASS over the coarse receivers, LIGHT_SHOTS for lamps
// and the sun (ray_blocked before the depth tests); SUB_DISCS adds a cluster shot's
// sub-discs, EMITTER_PROBE makes the probe's counting pass. On llvmpipe an invocation pays
// for code that its program holds even where it never runs it (issue 10): the ray test alone
// made element shots' gathers ~19% slower. A quad lamp's per-texel shots over the court of
// bench_density.py, 8 iterations: gather 10.6 s with one program for all, 7.2 with the
// lamp, sun and coarse paths out, 5.3 with the sub-discs and the probe out too.
uniform isampler2D u_tri_ids;  // nearest triangle per texel (-1: none), lamp and sun maps
uniform int u_vis_res;
uniform float u_depth_tol;
uniform int u_neighbours;
// 1, set when the program is made (GatherPrograms::get). Loops of a constant count are
// unrolled, and llvmpipe runs every copy for every lane; a bound times u_one keeps a loop,
// which ends as soon as no lane needs another pass (k_ring, the lamps' ray test).
uniform int u_one;
uniform bool u_strict_side;   // second hemisphere of a point light: plane points belong to the first
// MODE_ELEMENT
uniform float u_far_regulariser;   // 1: the paper's disc term (eq. 2); 0: point kernel
// Emission profiles (ElementShot::mask): the shot's light toward a receiver times a mask of
// the direction from the shooter to it. 1: a spot lamp's sphere (Mesh::spot_masked), the
// spot's cone about u_mask_axis (Cycles masks a spot's sphere light by the direction from the
// sampled light point), u_mask_shape as u_spot; 2: an area lamp's Spread (Mesh::spread),
// Cycles' soft-box grid about the shooter's normal, u_mask_shape = (tan a, 1 / (tan a - a)).
uniform int u_mask;
uniform vec3 u_mask_axis;
uniform vec3 u_mask_shape;
// MODE_POINT: I(d) = u_intensity * distribution(d)  (W/sr)
uniform vec3 u_intensity;
uniform int u_distribution;   // 0 isotropic, 1 spot, 2 light distribution texture
uniform vec3 u_axis;          // spot axis / luminaire n0 (nadir)
uniform vec3 u_r0;            // luminaire C0 direction
uniform vec3 u_u0;            // luminaire C90 direction
uniform vec3 u_spot;          // cos(half angle), smooth width in cosine, cosine falloff
uniform sampler2D u_ldt;
uniform vec3 u_ldt_shape;     // gamma_max (deg), width, height
// MODE_DIRECTIONAL
uniform vec3 u_sun_dir;       // direction the light travels
uniform vec3 u_sun_irradiance;

const float PI = 3.14159265358979;

// Paper 3.2, eqs. 13-14 generalised to gamma_max (90: half space, 180: full sphere).
float ldt_lookup(vec3 d) {
    float gamma = degrees(acos(clamp(dot(d, u_axis), -1.0, 1.0)));
    if (gamma > u_ldt_shape.x + 1e-4) return 0.0;
    float c = degrees(atan(dot(d, u_u0), dot(d, u_r0)));
    if (c < 0.0) c += 360.0;
    float w = u_ldt_shape.y, h = u_ldt_shape.z;
    vec2 uv = vec2((0.5 + gamma / u_ldt_shape.x * (w - 1.0)) / w, (0.5 + c / 360.0 * h) / h);
    return texture(u_ldt, uv).r;
}

float distribution(vec3 d) {
    if (u_distribution == 1) return spot_mask(u_spot, u_axis, d);
    if (u_distribution == 2) return ldt_lookup(d);
    return 1.0;
}

// Receiver back projection: the map is tessellated finely enough (visibility.tesc) to
// follow the true projection, so the receiver projects its own position exactly; then the
// depth test with a tolerance, optionally against the 8 neighbouring texels (paper Fig. 3).
// The receiver's depth at texel q is its own plane's along q's centre ray, the number the
// map stores when q shows this surface (exact_depth), so a visible receiver matches to
// float rounding; its own distance where the plane gives none (grazing, orthographic).
// depths_at: at texel q, the receiver's depth (plane, own depth z) and the map's.
// Orthographic maps (suns, sky): on the receiver's own texel, its plane's depth on that
// texel's ray, which is what the map holds there when it shows this surface (an open floor
// under a uniform sky read 0.26% low with the receiver's own depth: the slope across the
// sub-texel offset fell outside the tolerance on one side). On neighbours its own depth,
// as before: there the plane's depth lit floors beside walls from outside (a closed room
// under the sky 0.94% instead of 0.15%).
float ortho_plane_depth(ivec2 q, vec4 plane, float own) {
    if (abs(plane.z) < 1e-3 * length(plane.xyz)) return own;  // plane along the rays
    vec2 v = ((vec2(q) + 0.5) / float(u_vis_res) * 2.0 - 1.0) / u_ortho_scale.xy;
    float vz = (plane.w - plane.x * v.x - plane.y * v.y) / plane.z;
    return vz * u_ortho_scale.z * 0.5 + 0.5;
}

// The receiver's depth at hemisphere-map texel q: its plane's on q's centre ray (what the map
// holds there when q shows this surface) where exact_depth takes it, and also where that ray
// meets the plane nearer than the receiver by more: a plane seen at a grazing angle from a
// shooter close to it (a floor 2 cm below the shooter block of the wall sliver above it)
// changes depth by far more than 1% of the range across one texel, and the receiver's own,
// farther distance then read as hidden behind its own surface (a closed cube of aspect-30
// slivers: floor points 1 mm from the wall got 40% of the wall's light, 0.975 with this).
// Where the ray meets the plane farther than the receiver, its own distance stays: what
// the map shows between the two lies behind the receiver.
float receiver_depth(ivec2 q, vec4 plane, float z) {
    float e = plane_depth(texel_centre(q, u_vis_res), plane, u_near_far);
    return (e >= 0.0 && (e < z || abs(e - z) < 0.01)) ? e : z;
}

vec2 depths_at(ivec2 q, vec4 plane, float z, bool own_texel) {
    q = clamp(q, ivec2(0), ivec2(u_vis_res - 1));
#ifdef LIGHT_SHOTS
    if (u_mode != MODE_DIRECTIONAL) z = receiver_depth(q, plane, z);
    else if (own_texel) z = ortho_plane_depth(q, plane, z);
#else
    z = receiver_depth(q, plane, z);  // element shots: hemisphere maps only
#endif
    return vec2(z, texelFetch(u_depth, q, 0).r);
}

// The 8 texels around a receiver's own, walked by a loop with a uniform bound (8 u_neighbours):
// llvmpipe runs every instruction of a shader for all lanes, whatever its branches say,
// and leaves a loop only when no lane is left in it. A constant 3x3 loop is unrolled, so its
// 8 depth tests ran for every receiver, where a loop stops after its first pass when all
// of them passed on their own texel.
const ivec2 k_ring[8] = ivec2[8](ivec2(-1, -1), ivec2(0, -1), ivec2(1, -1), ivec2(-1, 0), ivec2(1, 0),
                                 ivec2(-1, 1), ivec2(0, 1), ivec2(1, 1));

// Whether the texel shows the receiver or something behind it.
bool passes(vec2 d) { return d.x <= d.y + u_depth_tol; }
// A neighbour stands in for the receiver only where it shows a surface (paper Fig. 3: the
// receiver's own, or what lies beside it).  An empty texel (cleared to depth 1: nothing
// there) passes every depth test, so beside a silhouette a receiver whose own texel is hidden
// by an occluder near it was lit through it: a closed room under a uniform sky let 1.9% of
// open ground's sky light in along its walls, 0.18% with this.
bool neighbour_passes(vec2 d) { return d.y < 1.0 && passes(d); }

// Whether what hides the receiver on its own texel (depths own) lies within k_near_occluder
// map texels (world footprint at the receiver p) in front of it: a surface in contact, or
// the receiver's own surroundings, the case the 8-neighbour test is for (paper Fig. 3: the
// texel centre's ray meets an adjacent surface although the receiver itself is in view). An
// occluder farther in front casts a shadow edge onto the receiver; accepting a neighbour
// texel there moves every shadow edge one map texel toward the dark side. Measured on a 1 m²
// lamp over a box on a floor: the penumbra 2-3x too bright with or without finer receivers,
// the room of the scaling bench +10% on its floor.
const float k_near_occluder = 4.0;
// World length of a map depth difference d, and a map texel's world width at p.
float depth_span(float d) {
    return u_mode == MODE_DIRECTIONAL ? d * 2.0 / abs(u_ortho_scale.z)  // depth [0, 1] over 2 / scale
                                      : d * (u_near_far.y - u_near_far.x);  // linear depth
}
float map_footprint(vec3 p) {
    return u_mode == MODE_DIRECTIONAL ? 2.0 / (abs(u_ortho_scale.x) * float(u_vis_res))
                                      : length(p - sv.origin) * 4.0 / float(u_vis_res);  // stereographic: <= 4 / res rad
}
bool occluder_is_near(vec2 own, vec3 p) { return depth_span(own.x - own.y) <= k_near_occluder * map_footprint(p); }

#ifdef LIGHT_SHOTS
// Whether the receiver point p's ray to the light (the lamp's position, or toward the sun)
// crosses a triangle its map texel or the 8 around it show, or one that continues such a
// triangle's surface (occluder_edges). The map's depth cannot tell a wall in contact from
// the receiver's own surroundings within a texel (a closed room of zero-thickness walls
// under a sun lit a band of its floor along the wall: the depth tolerance is a fraction of
// the whole map's depth range, and the receiver's plane at the texel centre can lie outside
// the wall where that plane is in the open); the triangle drawn there can tell exactly.
// Only real crossings count, beyond 1% of a
// map texel (a receiver on the triangle, or coplanar with it, is not behind it), so a shadow
// falls only where geometry casts it; a convex mesh never meets its own faces.
layout(std430, binding = 30) readonly buffer TriEdges { ivec4 tri_edges[]; };
const int k_walk_steps = 4;
// From triangle j, whose plane the ray crosses in front of p, across the edge the crossing
// lies beyond, while the crossing stays outside: a texel shows one triangle, but the ray may
// cross the one next to it, which no texel centre nearby shows (a thin wedge at a vertex of a
// wall seen at a grazing angle: 1% of the closed room's floor lit with the shown ones alone).
bool walk_crosses(int j, int ti, vec3 p, vec3 dir, float t_min, float t_max) {
    for (int step = 0; step < k_walk_steps * u_one; ++step) {
        vec3 a = tris[j].p[0].xyz, e1 = tris[j].p[1].xyz - a, e2 = tris[j].p[2].xyz - a;
        vec3 h = cross(dir, e2);
        float det = dot(e1, h);
        if (abs(det) <= 1e-6 * length(e1) * length(h)) return false;  // ray along the plane
        float f = 1.0 / det;
        vec3 s = p - a, q = cross(s, e1);
        float t = f * dot(e2, q);
        if (!(t > t_min && t < t_max)) return false;  // the plane is not between p and the light
        float u = f * dot(s, h), v = f * dot(dir, q), w = 1.0 - u - v;  // corners 1, 2, 0
        if (min(min(u, v), w) >= -1e-5) return true;
        // Edge k joins corners k and k + 1: beyond w (corner 0) lies edge 1, u edge 2, v edge 0.
        int k = (w <= u && w <= v) ? 1 : (u <= v ? 2 : 0);
        j = tri_edges[j][k];
        if (j < 0 || j == ti) return false;
    }
    return false;
}

bool ray_blocked(vec3 p, int ti, ivec2 texel, bool near_only) {
    // Toward the light: unit toward the sun, or t in (0, 1) along the segment to the lamp.
    bool parallel = u_mode == MODE_DIRECTIONAL;
    vec3 dir = parallel ? vec3(0.0, 0.0, -sign(u_ortho_scale.z)) * sv.frame_t : sv.origin - p;
    float t_max = parallel ? 1e30 : 1.0 - 1e-4;
    float footprint = map_footprint(p);
    float t_min = 0.01 * footprint / length(dir);
    // Near field only where the receiver's texel shows a surface: an occluder farther in
    // front than the depth tolerance and a few map texels is told by the depth test as well,
    // and there the map's texel steps are what the four footprint points smooth into a
    // straight edge (tested against the ray instead, the shadow edge of test_shadow_edge.py
    // was rougher: 0.16 / 0.44 texel against 0.12 / 0.24). An empty texel tells nothing,
    // nor a hemisphere map's horizon band (visible_at): there the whole ray is tested.
    if (near_only) t_max = min(t_max, 2.0 * (depth_span(u_depth_tol) + k_near_occluder * footprint) / length(dir));
    int last = -1;
    for (int k = 0; k < 9 * u_one; ++k) {  // the 3x3 texels, row by row
        int j = texelFetch(u_tri_ids, clamp(texel + ivec2(k % 3 - 1, k / 3 - 1), ivec2(0), ivec2(u_vis_res - 1)), 0).r;
        if (j < 0 || j == ti || j == last) continue;
        last = j;
        if (walk_crosses(j, ti, p, dir, t_min, t_max)) return true;
    }
    return false;
}
#endif

bool visible_at(Elem el, vec3 at);
bool visible(Elem el) { return visible_at(el, elem_pos(el)); }

// A lamp's or the sun's hard shadow: visibility tested once at the texel centre is a
// per-texel step, whose 50% contour after bilinear interpolation is a staircase wandering by
// up to half a texel along every edge not aligned with the texel grid (issue 13: RMS 0.42
// texel, worst 0.89 on a square's shadow turned 20°). The element takes its lit share at
// four points of its footprint instead (a rotated grid a quarter texel apart, the tile map's
// texel steps): 0.12 / 0.24, what is left being the bilinear filter over box-filtered texels
// (the full 4x4 grid where the four disagree was no straighter). A point less than a quarter
// texel inside its triangle is tested at the element's own position (outline elements sit a
// quarter texel inside): nearer the edge it could stand under a wall in contact. Soft light
// (sky directions, surfaces) keeps one test: its visibility changes little across a texel.
uniform bool u_supersample;
const vec2 k_footprint[4] = vec2[4](vec2(-0.375, -0.125), vec2(0.125, -0.375), vec2(0.375, 0.125), vec2(-0.125, 0.375));
float lit_share(Elem el) {
    if (!u_supersample) return visible(el) ? 1.0 : 0.0;
    int ti = int(el.tri);
    vec3 p0 = tris[ti].p[0].xyz, e1 = tris[ti].p[1].xyz - p0, e2 = tris[ti].p[2].xyz - p0;
    vec3 dots = vec3(dot(e1, e1), dot(e1, e2), dot(e2, e2));
    float det = dots.x * dots.z - dots.y * dots.y;
    // Per barycentric coordinate (b0, b1, b2), a quarter texel over the triangle's height
    // there (sqrt(det) is twice the area): closer to an edge than the outline elements' own
    // positions, a point would stand nearer a wall in contact than they do
    // (a sun leak at a zero-thickness wall was 15% wider with points an eighth of a texel in,
    // before the ray test closed it).
    float quarter = 0.25 * length(tris[ti].texel_x.xyz) / sqrt(det);
    vec3 margin = quarter * vec3(length(e2 - e1), sqrt(dots.z), sqrt(dots.x));
    float lit = 0.0;
    for (int k = 0; k < 4 * u_one; ++k) {
        vec3 p = elem_pos(el) + tris[ti].texel_x.xyz * k_footprint[k].x + tris[ti].texel_y.xyz * k_footprint[k].y;
        vec3 q = p - p0;
        float b1 = (dots.z * dot(q, e1) - dots.y * dot(q, e2)) / det;
        float b2 = (dots.x * dot(q, e2) - dots.y * dot(q, e1)) / det;
        if (!(b1 >= margin.y && b2 >= margin.z && 1.0 - b1 - b2 >= margin.x)) p = elem_pos(el);
        // A point beyond a point light's hemisphere plane projects outside this map's disc,
        // onto texels nothing is drawn on, and read as lit: an element at the lamp's height
        // took light through a wall 0.3 m from the lamp (its four points straddle the plane).
        // The element's own position, on this side (the gather's side test), stands in.
        if (u_mode == MODE_POINT && (sv.frame_t * (p - sv.origin)).z <= 0.0) p = elem_pos(el);
        if (visible_at(el, p)) lit += 0.25;
    }
    return lit;
}

bool visible_at(Elem el, vec3 at) {
    vec4 clip = visibility_clip(at, sv.origin, sv.frame_t, u_near_far, u_mode, u_ortho_scale);
    if (clip.w <= 0.0) return false;
    vec3 ndc = clip.xyz / clip.w;
    float z = ndc.z * 0.5 + 0.5;
    ivec2 texel = ivec2(floor((ndc.xy * 0.5 + 0.5) * float(u_vis_res)));
    int ti = int(el.tri);  // members read one by one: a whole Tri is 7 vec4 per receiver
    vec3 p0 = tris[ti].p[0].xyz;
    vec3 pn = cross(tris[ti].p[1].xyz - p0, tris[ti].p[2].xyz - p0);
    vec4 plane = vec4(sv.frame_t * pn, dot(pn, at - sv.origin));  // as visibility.tese
#ifdef LIGHT_SHOTS
    {
        // The whole ray where the map tells nothing (an empty texel) or too little: within
        // 4 texels of a hemisphere map's horizon circle, where triangles crossing the
        // shooter's plane are drawn from chords (visibility.tese): a wall 0.3 m from a lamp
        // let it light 17 of the room's 23 040 test points at its height without this.
        bool empty = texelFetch(u_depth, clamp(texel, ivec2(0), ivec2(u_vis_res - 1)), 0).r >= 1.0;
        bool horizon = u_mode == MODE_POINT && length(ndc.xy) > 1.0 - 8.0 / float(u_vis_res);
        if (ray_blocked(at, ti, texel, !(empty || horizon))) return false;
    }
#endif
    vec2 own = depths_at(texel, plane, z, true);
#ifdef LIGHT_SHOTS
    if (u_mode == MODE_DIRECTIONAL && u_neighbours != 0 && own.y >= 1.0) {
        // Nothing was drawn on the receiver's own texel, though the receiver is drawn too:
        // it lies at a silhouette, between its own coverage and an occluder's edge (a floor
        // element a quarter texel from a wall, under a sun: the wall and the floor both end
        // there). Surfaces on the neighbouring texels decide; only with none is it in the
        // open. (Passing it: the closed room's sky leak 0.22% instead of 0.15%, its floor
        // texels lit by one sun along the walls 176 instead of 146 of 32 k.) Orthographic
        // maps only: in a shooter's hemisphere map an empty texel is open sky next to the
        // receiver far more often (split clusters near a wall: 4.0% -> 7.0% RMS with it).
        bool drawn = false;
        for (int k = 0; k < 8 * u_neighbours; ++k) {  // u_neighbours is 1 here (see k_ring)
            vec2 d = depths_at(texel + k_ring[k], plane, z, false);
            if (d.y >= 1.0) continue;
            if (passes(d)) return true;
            drawn = true;
        }
        return !drawn;
    }
#endif
    if (passes(own)) return true;  // most visible receivers pass on their own texel
    if (u_neighbours == 0 || !occluder_is_near(own, at)) return false;
    for (int k = 0; k < 8 * u_neighbours; ++k)
        if (neighbour_passes(depths_at(texel + k_ring[k], plane, z, false))) return true;
    return false;
}

// Irradiance from a point source averaged over the receiver element, approximated as a
// disc of its area around the foot point: finite as d -> 0, equal to I cos/d² when the
// element is small against the distance (a point light on a surface stays bounded).
float point_falloff(float d2, float cos_i, float area) {
    float h = sqrt(d2) * cos_i;
    float r2 = area / PI;
    float s = sqrt(h * h + r2);
    float g = 2.0 * h * h / (s * (s + h));  // 1 - h/s without cancellation, times 2h²/R²
    return cos_i / d2 * g;
}

// Disc approximation (eq. 2) for one source patch of area a at offset v from the receiver.
float disc_form_factor(vec3 v, float a, vec3 n, vec3 ns) {
    float d2 = dot(v, v);
    vec3 w = v * inversesqrt(d2);
    float cos_i = dot(n, w), cos_j = -dot(ns, w);
    if (cos_i <= 0.0 || cos_j <= 0.0) return 0.0;
    return a * cos_i * cos_j / (PI * d2 + u_far_regulariser * a);
}

// Near field: the disc approximation of a whole shooter block falls far below the true
// form factor close to it (at a contact edge it tends to 0 while the truth stays finite),
// and its errors there set how much energy a shot gains or loses, which high reflectances
// multiply by 1/(1-rho). The block shoots one (average) radiosity, so the exact answer is
// the form factor to the block's own surface: its square clipped to the triangle
// (atlas/tile_polygon.cpp), as a polygon.
uniform vec3 u_block_poly[8];  // vertices relative to u_block_poly_origin
// The point the outline's vertices are offsets from: the block's centre, or where the shot's
// view was written on the GPU (Engine::shoot_one_block) the outline's own centroid. Offsets
// from a nearby point keep a small block's shape in float32 far from the world origin.
uniform vec3 u_block_poly_origin;
// > 0: the outline's area, the scale then being the shot's element area over it (the
// area is the GPU's: Engine::shoot_one_block); 0: u_block_poly_scale is the scale.
uniform float u_block_poly_area;
uniform int u_block_poly_count;
uniform float u_polygon_range;  // squared distance / block area below which to use the polygon
// The block's element area over its outline's area: elements share their triangle's whole
// area (elements.cpp), texels the coverage raster missed included, so the outline alone
// would deliver ~0.2% too little per-texel block (emissive square, shoot level 0).
uniform float u_block_poly_scale;

// Lambert's term of one contour edge a -> b (vertices relative to the receiver).
float edge_term(vec3 a, vec3 b, vec3 n) {
    vec3 g = cross(a, b);
    float gl = length(g);
    return gl > 0.0 ? atan(gl, dot(a, b)) * dot(n, g) / gl : 0.0;
}

// Exact point-to-polygon form factor (Lambert's contour integral) of the convex polygon
// c + u_block_poly[i] (c: block centre relative to the receiver), clipped to the receiver's
// front half space dot(n, r) >= 0. The clipped contour is walked edge by edge without being
// stored: a convex polygon leaves the half space at most once (exit) and re-enters once
// (entry), and the clipped contour closes with the chord exit -> entry. A stored, dynamically
// indexed polygon (Sutherland-Hodgman into vec3[9]) made llvmpipe spill every lane's array
// to memory: the gather ran ~1.7x slower than with this walk.
// Each edge takes one edge_term, of the part of it in the half space (the whole edge, from
// or to its crossing, or nothing): llvmpipe runs both sides of every branch for all lanes,
// and a term per case was three atan evaluations per edge. An edge wholly outside gives
// the degenerate segment p -> p, whose term is 0.
float polygon_form_factor(vec3 c, vec3 n) {
    float sum = 0.0;
    vec3 a = c + u_block_poly[0];
    float da = dot(n, a);
    vec3 exit_p = vec3(0.0), entry_p = vec3(0.0);
    bool clipped = false;
    for (int i = 0; i < u_block_poly_count; ++i) {
        vec3 b = c + u_block_poly[(i + 1) % u_block_poly_count];
        float db = dot(n, b);
        bool in_a = da >= 0.0, in_b = db >= 0.0;
        vec3 p = in_a == in_b ? a : a + (b - a) * (da / (da - db));
        sum += edge_term(in_a ? a : p, in_b ? b : p, n);
        if (in_a && !in_b) exit_p = p;
        if (in_b && !in_a) entry_p = p;
        clipped = clipped || in_a != in_b;
        a = b;
        da = db;
    }
    if (clipped) sum += edge_term(exit_p, entry_p, n);
    return abs(sum) / (2.0 * PI);
}

// Near field of a cluster shot (atlas/cluster_frame.h): the members' unshot power binned
// over the cluster's plane by cluster_bins.comp, each cell a disc of its own area at the
// centre of its power (eq. 2 per cell). The sum, relative to the shot's radiosity
// (sv.sub_norm = its spread area / its power), is the form factor the rest of the shot uses.
layout(std430, binding = 29) readonly buffer SubDiscs { vec4 sub_discs[32]; };
uniform int u_sub_discs;  // 0: none (SUB_DISCS only)
float sub_disc_form_factor(vec3 x, vec3 n) {
    float sum = 0.0;
    for (int b = 0; b < u_sub_discs; ++b) {
        vec4 d = sub_discs[b];
        float a = sub_discs[16 + b].x;
        vec3 v = d.xyz - x;
        if (d.w <= 0.0 || a <= 0.0 || dot(v, v) <= 0.0) continue;
        sum += d.w / a * disc_form_factor(v, a, n, sv.normal);  // B_b F_b
    }
    return sum * sv.sub_norm;
}

float block_form_factor(vec3 x, vec3 n) {
    float scale = u_block_poly_area > 0.0 ? clamp(sv.area / u_block_poly_area, 0.5, 2.0) : u_block_poly_scale;
    return scale * polygon_form_factor(u_block_poly_origin - x, n);
}

// An element shot's form factor to receiver x (normal n) at v = origin - x, d2 = |v|^2, in
// front of the shooter: the sub-discs or the block's polygon near it, else the disc; times
// its emission profile.
float element_form_factor(vec3 x, vec3 n, vec3 v, float d2) {
    float f;
#ifdef SUB_DISCS
    if (d2 < u_polygon_range * sv.area && u_sub_discs > 0) {
        f = sub_disc_form_factor(x, n);
    } else
#endif
    if (d2 < u_polygon_range * sv.area && u_block_poly_count >= 3) {
        f = block_form_factor(x, n);
    } else {
        f = disc_form_factor(v, sv.area, n, sv.normal);  // Wallace et al., eq. 2
    }
    if (u_mask == 1) f *= spot_mask(u_mask_shape, u_mask_axis, -v * inversesqrt(d2));
    else if (u_mask == 2) f *= spread_mask(u_mask_shape, -dot(sv.normal, v) * inversesqrt(d2));
    return f;
}

#ifdef COARSE_PASS
// Receiver hierarchy, pass 1 (Engine::gather_receivers): over the coarse receivers
// receiver_cull.comp listed, each one's form factor with visibility into coarse_ff (and
// coarse_acc). A program of its own: on llvmpipe every invocation of the whole gather paid
// about two thirds of this pass's time for code it never ran (lamp, sun and per-texel
// paths); the court of bench_density.py, 324 blocks: an invocation that returned at once
// still cost 9.6 of the 14.4 ms per block.
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= int(near_count)) return;
    e = near_list[e];
    coarse_ff[e] = 0.0;
    Elem el = elems[e];
    if (int(el.tri) == u_skip_tri) return;
    if (u_skip_cluster >= 0 && tri_cluster[int(el.tri)] == u_skip_cluster) return;
    vec3 x = elem_pos(el), n = elem_normal(el);
    vec3 v = sv.origin - x;
    float d2 = dot(v, v);
    if (d2 <= 0.0 || dot(sv.normal, v) >= 0.0) return;  // behind the shooter
    float f = element_form_factor(x, n, v, d2);
    if (f <= 0.0 || !visible(el)) return;
    coarse_ff[e] = f;
    if (u_accumulate) coarse_acc[e].rgb += f * sv.radiosity;
}
#elif !defined(LIGHT_SHOTS)
// Element shots (Engine::gather_program): per texel over a list (a near list, or the receivers a
// per-texel shot reaches) or over every element. Lamps and the sun have their own program
// below, for the reason COARSE_PASS has.
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (u_use_list) {
        if (e >= int(near_count)) return;
        e = near_list[e];
    } else if (e >= u_elem_count) {
        return;
    }
    if (u_deferred) shot_ff[e] = 0.0;
    Elem el = elems[e];
    if (int(el.tri) == u_skip_tri) return;
    if (u_skip_cluster >= 0 && tri_cluster[int(el.tri)] == u_skip_cluster) return;
    vec3 x = elem_pos(el), n = elem_normal(el);
    vec3 v = sv.origin - x;
    float d2 = dot(v, v);
    if (d2 <= 0.0 || dot(sv.normal, v) >= 0.0) return;  // behind the shooter
    float f = element_form_factor(x, n, v, d2);
    if (f <= 0.0) return;
#ifdef EMITTER_PROBE
    // count only: does anything shadow this emitter's light?
    if (visible(el)) atomicAdd(probe_lit, 1u);
    else atomicAdd(probe_occluded, 1u);
    return;
#endif
    if (!visible(el)) return;
    if (u_deferred) {
        shot_ff[e] = f;
        return;
    }
    vec3 irr = f * sv.radiosity;
    residual[e].rgb += shooting_rho(el) * irr;
    irradiance[e].rgb += irr;
}
#else
// Lamp and sun shots (Engine::shoot_emitter) over every element.
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= u_elem_count) return;
    Elem el = elems[e];
    vec3 x = elem_pos(el), n = elem_normal(el);
    vec3 irr;
    if (u_mode == MODE_POINT) {
        vec3 v = x - sv.origin;
        float side = (sv.frame_t * v).z;
        if (side < 0.0 || (u_strict_side && side == 0.0)) return;
        float d2 = dot(v, v);
        if (d2 <= 0.0) return;
        vec3 w = v * inversesqrt(d2);
        float cos_i = -dot(n, w);
        if (cos_i <= 0.0) return;
        float dist = distribution(w);
        if (dist <= 0.0) return;
        irr = u_intensity * dist * point_falloff(d2, cos_i, elem_area(el));
    } else {
        float cos_i = -dot(n, u_sun_dir);
        if (cos_i <= 0.0) return;
        irr = u_sun_irradiance * cos_i;
    }
    float share = lit_share(el);
    if (share <= 0.0) return;
    irr *= share;
    vec3 db = shooting_rho(el) * irr;
    residual[e].rgb += db;
    irradiance[e].rgb += irr;
}
#endif
