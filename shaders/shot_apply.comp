#version 450 core
// Energy check of one element shot, second pass: the receivers' form factors are scaled so
// that together they take exactly the covered fraction of the shooter's hemisphere (what a
// closed room must absorb; an open scene keeps its sky fraction). This removes the few per
// cent that discretised form factors gain or lose per shot, which high reflectances would
// otherwise compound into a large bias (1/(1-ρ) bounces).
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 2) buffer Radiosity { vec4 radiosity[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 8) readonly buffer ShotFactors { float shot_ff[]; };
layout(std430, binding = 9) readonly buffer Partials { vec4 partials[]; };
uniform int u_elem_count;
uniform int u_partials;
uniform float u_shooter_area;
uniform vec3 u_shooter_radiosity;
shared vec3 s_sum[256];
shared float s_scale;
void main() {
    uint lid = gl_LocalInvocationID.x;
    // Every workgroup sums the (few hundred) partials itself: no extra dispatch, no readback.
    vec3 acc = vec3(0.0);
    for (int k = int(lid); k < u_partials; k += 256) acc += partials[k].xyz;
    s_sum[lid] = acc;
    barrier();
    for (uint k = 128u; k > 0u; k >>= 1u) {
        if (lid < k) s_sum[lid] += s_sum[lid + k];
        barrier();
    }
    if (lid == 0u) {
        float taken = s_sum[0].x / max(u_shooter_area, 1e-30);  // Σ F_i A_i / A_s
        float covered = s_sum[0].z > 0.0 ? s_sum[0].y / s_sum[0].z : 0.0;
        s_scale = taken > 0.0 ? clamp(covered / taken, 0.5, 2.0) : 1.0;
    }
    barrier();
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= u_elem_count) return;
    float f = shot_ff[e];
    if (f <= 0.0) return;
    vec3 irr = f * s_scale * u_shooter_radiosity;
    vec3 db = elems[e].rho.rgb * irr;
    radiosity[e].rgb += db;
    residual[e].rgb += db;
    irradiance[e].rgb += irr;
}
