#version 450 core
// Post-process: element values into the page image (alpha 1 = occupied). The ambient term
// (eqs. 4-6) is added for display only: weight = reflectance for radiosity, 1 for irradiance.
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 2) readonly buffer Values { vec4 values[]; };
layout(rgba32f, binding = 0) uniform writeonly image2D u_page;
uniform int u_first;
uniform int u_count;
uniform vec3 u_ambient;
uniform bool u_weight_by_rho;
void main() {
    int i = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (i >= u_count) return;
    int e = u_first + i;
    Elem el = elems[e];
    vec3 amb = u_weight_by_rho ? el.rho.rgb * u_ambient : u_ambient;
    imageStore(u_page, ivec2(el.bary.zw), vec4(values[e].rgb + amb, 1.0));
}
