// Shared by every stage (inserted after #version): buffer layouts and the visibility
// projection, so the visibility map and the receivers' back projection use one formula.

struct Tri {
    vec4 p[3];      // world positions (w unused)
    ivec4 info;     // first element, element count, page, tile size
    ivec4 tile;     // tile origin x, y in page texels
    vec4 texel_x;   // world step of one texel along page x (the tile map is affine)
    vec4 texel_y;   // world step of one texel along page y
};

// 40 bytes: no vec3 or vec4 member, whose 16-byte alignment would pad the stride to 48 (on
// llvmpipe every byte per element is host memory, issue 10); vec2 members (8-byte aligned)
// where a scalar per component would cost llvmpipe one load each. atlas/elements.h GpuElem.
struct Elem {
    vec2 pos_xy;     // world position (m)
    vec2 pos_z_area; // and element area (m²)
    uint normal;     // shading normal (possibly normal-mapped), octahedral snorm16 x 2
    uint tri;        // global triangle index
    vec2 rho_rg;     // reflectance
    float rho_b;
    uint texel;      // page texel x | y << 16 (elem_texel)
};

vec3 elem_pos(Elem el) { return vec3(el.pos_xy, el.pos_z_area.x); }
vec4 elem_pos_area(Elem el) { return vec4(el.pos_xy, el.pos_z_area); }
float elem_area(Elem el) { return el.pos_z_area.y; }
vec3 elem_rho(Elem el) { return vec3(el.rho_rg, el.rho_b); }
// Octahedral unit vector (Cigolle et al. 2014), as atlas/elements.cpp encode_normal packs it:
// 16 bits per coordinate, within 1.3e-4 rad (tests/native/test_normal_encoding.cpp).
vec3 elem_normal(Elem el) {
    vec2 e = unpackSnorm2x16(el.normal);
    vec3 v = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (v.z < 0.0) v.xy = (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
    return normalize(v);
}
ivec2 elem_texel(Elem el) { return ivec2(int(el.texel & 0x7fffu), int(el.texel >> 16)); }
// A passive element: a calculation surface's (core/scene.h) or an in-place duplicate's
// (atlas/passive_triangles.h); atlas/elements.h k_calculation_bit.
bool elem_calculation(Elem el) { return (el.texel & 0x8000u) != 0u; }
// What a receiver takes of a shot in its energy check (shot_sum*.comp): F A, but nothing on a
// calculation surface, which is in no map (else a work plane would dim every other receiver).
// The flag is on the element: a per-triangle lookup cost the normalise phase 9%.
float taken(Elem el, float ff) { return elem_calculation(el) ? 0.0 : ff * elem_area(el); }
// The reflectance that re-shoots what an element receives: none for passive elements
// (calculation surfaces, in-place duplicates: atlas/passive_triangles.h), whose rho is for
// display only.
vec3 shooting_rho(Elem el) { return elem_calculation(el) ? vec3(0.0) : elem_rho(el); }

struct Shooter {
    vec4 pos_area;  // area-weighted centroid, total area
    vec4 normal;    // area-weighted normal (normalised), w = length of the area-weighted sum
    vec4 power;     // unshot power rgb (W), w = luminance
    vec4 block;     // x, y: page texel of the block's corner (its outline: atlas/tile_polygon.cpp)
};

// The shot in progress (issue 10: a loop that does not wait on read-backs): where it is
// seen from and what it shoots, one uniform block that the maps, the culls, the gathers and
// the applies read instead of uniforms. The CPU writes it for lamps, the sun, blocks of
// triangles shot in several and probes (Engine::write_shot_view); a cluster shot's and a
// one-block triangle shot's are written on the GPU from their shooter (shot_view.comp), so
// nothing is read back between the shooter's build and its apply. gpu/shot_view.h ShotView
// mirrors it (std140 and std430 lay it out alike).
struct ShotView {
    vec3 origin;     // shooter element / light position
    float valid;     // 0: nothing to shoot (a cluster without unshot power): map and lists empty
    mat3 frame_t;    // visibility frame (rows t, b, n)
    vec3 normal;     // shooter element normal (MODE_ELEMENT)
    float area;
    vec3 radiosity;  // its unshot radiosity, W/m²
    float sub_norm;  // a cluster's spread area / power (gather.comp sub_disc_form_factor)
};
#ifndef SHOT_VIEW_WRITER
layout(std140, binding = 0) uniform ShotViewBlock { ShotView sv; };
#endif

// Frame whose third row is n, as gpu/visibility_pass.cpp frame_from_normal.
mat3 frame_from_normal(vec3 n) {
    vec3 a = abs(n.x) > 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(a, n));
    vec3 b = cross(n, t);
    return transpose(mat3(t, b, n));
}

const int MODE_ELEMENT = 0;      // Lambertian area element (disc approximation, eq. 2)
const int MODE_POINT = 1;        // point emitter with an intensity distribution
const int MODE_DIRECTIONAL = 2;  // parallel light (orthographic map)

float luminance(vec3 c) { return dot(c, vec3(0.3, 0.59, 0.11)); }

// Exact depth of a plane along the stereographic ray through screen point s, in the map's
// [0, 1] depth units; -1 when the ray misses the plane or s is off the map. The plane is
// given in the shooter frame (n.v = w, v relative to the origin). The ray of s is
// (2s, 1 - r²) / (1 + r²).
float plane_depth(vec2 s, vec4 plane, vec2 near_far) {
    float r2 = dot(s, s);
    float denom = dot(plane.xyz, vec3(2.0 * s, 1.0 - r2));  // times (1 + r2), see below
    if (r2 >= 1.0 || denom == 0.0) return -1.0;
    float t = plane.w * (1.0 + r2) / denom;
    if (!(t > 0.0)) return -1.0;
    return (t - near_far.x) / (near_far.y - near_far.x);
}

// Screen point (map coordinates in [-1, 1]²) of the centre of texel q.
vec2 texel_centre(ivec2 q, int res) { return (vec2(q) + 0.5) / float(res) * 2.0 - 1.0; }

// The depth the map stores at texel q for a surface (visibility.frag) and a receiver
// compares there for its own plane (gather.comp): the plane's exact depth, or the
// interpolated one where the plane gives none or differs by more than 1% of the range
// (grazing rays, which the plane nearly contains). Both sides compare the same number, so
// no depth bias has to absorb interpolation error (a ceiling 1 cm behind a hanging panel
// used to leak through it).
float exact_depth(ivec2 q, int res, vec4 plane, vec2 near_far, float interpolated) {
    float e = plane_depth(texel_centre(q, res), plane, near_far);
    return (e >= 0.0 && abs(e - interpolated) < 0.01) ? e : interpolated;
}

// The depth a visibility map stores for a fragment (visibility.frag; orthographic depth is
// linear, already exact), in one place so that a pass comparing against a map computes the
// very value the map holds (boundary_count.frag).
float map_fragment_depth(int mode, ivec2 q, int res, vec4 plane, vec2 near_far, float frag_z) {
    return mode == MODE_DIRECTIONAL ? frag_z : exact_depth(q, res, plane, near_far, frag_z);
}

// Tessellation of the stereographic map (visibility.tesc), and map_split.comp's choice of
// which triangles need it: an edge is split into segments of at most MAX_EDGE_ANGLE as seen
// from the shooter.
const float MAX_EDGE_ANGLE = 0.12;  // radians (7 degrees): 1.4x the untessellated cost on llvmpipe (2 degrees: 9x)
// A triangle lying in the shooter's plane projects onto the horizon circle and receives
// nothing: it is dropped (its elevation sine below this everywhere).
const float HORIZON_SINE = 0.004;

float edge_level(vec3 a, vec3 b) {
    float angle = acos(clamp(dot(a, b), -1.0, 1.0));
    return clamp(ceil(angle / MAX_EDGE_ANGLE), 1.0, 64.0);
}

// A triangle's corners as unit directions in the shooter frame, and the highest and lowest
// elevation sine among them (visibility.tesc and map_split.comp decide from the same).
void view_directions(vec3 p0, vec3 p1, vec3 p2, vec3 origin, mat3 frame_t, out vec3 w[3], out float top,
                     out float bottom) {
    vec3 p[3] = vec3[3](p0, p1, p2);
    top = -1.0;
    bottom = 1.0;
    for (int k = 0; k < 3; ++k) {
        vec3 v = frame_t * (p[k] - origin);
        w[k] = v / max(length(v), 1e-30);
        top = max(top, w[k].z);
        bottom = min(bottom, w[k].z);
    }
}

// Stereographic hemisphere projection in homogeneous form: x/w = v.x/(|v| + v.z) is the
// stereographic map of direction v/|v|; w >= 0 for every direction, so points behind the
// shooter's plane stay finite until the clip plane removes them. Depth is the paper's
// linear depth in distance (Algorithm 1), mapped to [-1, 1] over [near, far].
// Directional mode: orthographic along -frame[2], xy scaled by ortho_scale.
vec4 visibility_clip(vec3 p, vec3 origin, mat3 frame_t, vec2 near_far, int mode, vec3 ortho_scale) {
    vec3 v = frame_t * (p - origin);
    if (mode == MODE_DIRECTIONAL) {
        vec3 s = v * ortho_scale;  // already in [-1, 1]^3 over the scene bounds
        return vec4(s.xy, s.z, 1.0);
    }
    float d = length(v);
    float w = d + v.z;
    float depth = 2.0 * (d - near_far.x) / (near_far.y - near_far.x) - 1.0;
    return vec4(v.x, v.y, depth * w, w);
}

// Blender's spot: zero outside the cone, smoothstep over the blend region; Cycles 3.x also
// multiplies by the cosine to the axis (spot_attenuation), 4.x does not. shape as u_spot
// (gather.comp). Here because receiver_cull.comp drops what it zeroes.
float spot_mask(vec3 shape, vec3 axis, vec3 d) {
    float t = dot(d, axis);
    if (t <= shape.x) return 0.0;
    float x = t - shape.x;
    float mask = (shape.y > 0.0 && x < shape.y) ? smoothstep(0.0, shape.y, x) : 1.0;
    return shape.z > 0.5 ? mask * t : mask;
}

// Cycles' area light Spread (area_light_spread_attenuation) at cos t to the lamp's normal:
// max(tan a - tan t, 0) / (tan a - a), which keeps the lamp's power; shape = (tan a,
// 1 / (tan a - a)).
float spread_mask(vec3 shape, float cos_t) {
    if (cos_t <= 0.0) return 0.0;
    float tan_t = sqrt(max(1.0 - cos_t * cos_t, 0.0)) / cos_t;
    return max(shape.x - tan_t, 0.0) * shape.y;
}
