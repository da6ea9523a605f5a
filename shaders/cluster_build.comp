#version 450 core
// One cluster shot's shooter element (atlas/clusters.h): the cluster's unshot power, its
// total area and power-weighted normal, shot from the member element nearest to the power-
// weighted centroid (a point on a real surface: the centroid of a floor patch with a box
// on it may lie inside the box); shooters[1] is the same shot from its brightest element.
// The members' residual is zeroed after the shot (cluster_zero.comp); the gather skips the
// cluster's own receivers.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) readonly buffer Residual { vec4 residual[]; };
layout(std430, binding = 7) writeonly buffer Shooters { Shooter shooters[]; };
layout(std430, binding = 11) readonly buffer ClusterRanges { ivec4 cluster_ranges[]; };
layout(std430, binding = 12) readonly buffer ClusterRuns { ivec2 cluster_runs[]; };  // .z, .w of a range: its runs
uniform int u_cluster;
shared vec4 s_a[256];
shared vec4 s_b[256];
shared vec4 s_c[256];
shared float s_d[256];
shared float s_e[256];  // Σ B_i² A_i (luminance): the area the power is spread over, below
shared int s_i[256];
shared float s_f[256];  // the brightest member element: the shot's second point
shared int s_j[256];
void reduce_sums(uint lid) {
    for (uint s = 128u; s > 0u; s >>= 1u) {
        if (lid < s) {
            s_a[lid] += s_a[lid + s];
            s_b[lid] += s_b[lid + s];
            s_c[lid] += s_c[lid + s];
            s_e[lid] += s_e[lid + s];
        }
        barrier();
    }
}
void main() {
    uint lid = gl_LocalInvocationID.x;
    ivec4 r = cluster_ranges[u_cluster];
    vec4 pos = vec4(0.0), nrm = vec4(0.0), pw = vec4(0.0);  // pw.w: total area
    float sq = 0.0;
    for (int q = r.z; q < r.z + r.w; ++q) {
        ivec2 run = cluster_runs[q];
        for (int i = int(lid); i < run.y; i += 256) {
            int e = run.x + i;
            Elem el = elems[e];
            vec3 p = residual[e].rgb * elem_area(el);
            float w = luminance(p);
            pos += vec4(elem_pos(el) * w, w);
            nrm += vec4(elem_normal(el) * w, 1.0);
            pw += vec4(p, elem_area(el));
            if (elem_area(el) > 0.0) sq += w * w / elem_area(el);  // B² A with B = w / A
        }
    }
    s_e[lid] = sq;
    s_a[lid] = pos;
    s_b[lid] = nrm;
    s_c[lid] = pw;
    barrier();
    reduce_sums(lid);
    vec3 centre = s_a[0].w > 0.0 ? s_a[0].xyz / s_a[0].w : vec3(0.0);
    vec4 total_pw = s_c[0];  // rgb power, area
    float total_area = total_pw.w, total_power = s_a[0].w;
    // Only a lit element may be the shot's point: the element nearest the centroid of a floor
    // patch can lie under a box, where a dark one certainly sees only the box's inside. (The
    // box room's 22 such shots of 1 014 came from elements lit through the contact edge,
    // which this does not exclude: Engine::shoot_cluster's back-face test catches those.)
    float lit = 0.05 * total_power / max(total_area, 1e-30);  // of the mean unshot radiosity
    float best = 3.0e38, brightest = -1.0;
    int index = -1, bright_index = -1;
    for (int q = r.z; q < r.z + r.w; ++q) {
        ivec2 run = cluster_runs[q];
        for (int i = int(lid); i < run.y; i += 256) {
            int e = run.x + i;
            vec3 d = elem_pos(elems[e]) - centre;
            float d2 = dot(d, d);
            float b = luminance(residual[e].rgb);
            if (d2 < best && b >= lit) { best = d2; index = e; }
            if (b > brightest) { brightest = b; bright_index = e; }
        }
    }
    s_d[lid] = best;
    s_i[lid] = index;
    s_f[lid] = brightest;
    s_j[lid] = bright_index;
    barrier();
    for (uint s = 128u; s > 0u; s >>= 1u) {
        if (lid < s && s_i[lid + s] >= 0 && (s_i[lid] < 0 || s_d[lid + s] < s_d[lid])) {
            s_d[lid] = s_d[lid + s];
            s_i[lid] = s_i[lid + s];
        }
        if (lid < s && s_f[lid + s] > s_f[lid]) {
            s_f[lid] = s_f[lid + s];
            s_j[lid] = s_j[lid + s];
        }
        barrier();
    }
    if (lid == 0u) {
        Shooter sh;
        float len = length(s_b[0].xyz);
        // The disc it shoots as has the area its power is spread over, (Σ B A)² / Σ B² A
        // (the whole area when its residual is uniform, the lit part when a lamp lit only
        // part of it): with the whole area, eq. 2's regulariser (π r² + A) dimmed every
        // receiver within a few cluster sizes (a wall beside a spot-lit floor: -14%).
        float p = total_power;
        float spread = s_e[0] > 0.0 ? min(total_area, p * p / s_e[0]) : total_area;
        sh.pos_area = s_i[0] >= 0 ? vec4(elem_pos(elems[s_i[0]]), spread) : vec4(0.0);
        sh.normal = vec4(len > 0.0 ? s_b[0].xyz / len : vec3(0.0), s_b[0].w);
        sh.power = vec4(total_pw.rgb, luminance(total_pw.rgb));
        sh.block = vec4(-1.0);
        shooters[0] = sh;
        // The same shot from its brightest element, for when the first point is buried.
        if (s_j[0] >= 0) sh.pos_area.xyz = elem_pos(elems[s_j[0]]);
        shooters[1] = sh;
    }
}
