#version 450 core
// Per shooter cluster, one workgroup each: what core/region_error.h weighs, summed over
// its members' elements: area, luminance of the unshot power, of the irradiance x area, of
// the reflectance x area, and position x area. A passive element (a work plane) counts
// with its irradiance only: it is checked, but it never shoots. Engine::region_error_now reads the 2 vec4 per cluster back (48 KB at 1 500
// clusters) instead of every element (290 MB at 198 k triangles).
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) readonly buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) readonly buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 12) readonly buffer ClusterRuns { ivec2 cluster_runs[]; };  // .z, .w of a range: its runs
layout(std430, binding = 30) writeonly buffer Regions { vec4 regions[]; };  // 2 per cluster
uniform int u_first;  // dispatches of up to 65 535 clusters
shared vec4 s_a[64];
shared vec3 s_b[64];
void main() {
    uint lid = gl_LocalInvocationID.x;
    int c = u_first + int(gl_WorkGroupID.x);
    ivec4 r = cluster_ranges[c];
    vec4 a = vec4(0.0);  // area, unshot, irradiance, reflectance
    vec3 b = vec3(0.0);  // position
    for (int q = r.z; q < r.z + r.w; ++q) {
        ivec2 run = cluster_runs[q];
        for (int i = int(lid); i < run.y; i += 64) {
            Elem el = elems[run.x + i];
            float area = elem_area(el);
            bool passive = elem_calculation(el);
            a += area * vec4(1.0, passive ? 0.0 : luminance(residual[run.x + i].rgb),
                             luminance(irradiance[run.x + i].rgb), passive ? 0.0 : luminance(elem_rho(el)));
            b += area * elem_pos(el);
        }
    }
    s_a[lid] = a;
    s_b[lid] = b;
    barrier();
    for (uint s = 32u; s > 0u; s >>= 1) {
        if (lid < s) {
            s_a[lid] += s_a[lid + s];
            s_b[lid] += s_b[lid + s];
        }
        barrier();
    }
    if (lid == 0u) {
        regions[2 * c] = s_a[0];
        regions[2 * c + 1] = vec4(s_b[0], 0.0);
    }
}
