// Shared by every stage (inserted after #version): buffer layouts and the visibility
// projection, so the visibility map and the receivers' back projection use one formula.

struct Tri {
    vec4 p[3];      // world positions (w unused)
    ivec4 info;     // first element, element count, page, tile size
    ivec4 tile;     // tile origin x, y in page texels
    vec4 texel_x;   // world step of one texel along page x (the tile map is affine)
    vec4 texel_y;   // world step of one texel along page y
};

struct Elem {
    vec4 pos_area;  // world position (m), element area (m²)
    vec4 normal;    // shading normal (possibly normal-mapped), w = triangle index
    vec4 rho;       // reflectance rgb
    vec4 bary;      // barycentrics (u, v) on its triangle, page texel (x, y) as floats
};

struct Shooter {
    vec4 pos_area;  // area-weighted centroid, total area
    vec4 normal;    // area-weighted normal (normalised), w = element count
    vec4 power;     // unshot power rgb (W), w = luminance
    vec4 range;     // x: first element of the block, y: element count (contiguous range)
};

const int MODE_ELEMENT = 0;      // Lambertian area element (disc approximation, eq. 2)
const int MODE_POINT = 1;        // point emitter with an intensity distribution
const int MODE_DIRECTIONAL = 2;  // parallel light (orthographic map)

float luminance(vec3 c) { return dot(c, vec3(0.3, 0.59, 0.11)); }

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
