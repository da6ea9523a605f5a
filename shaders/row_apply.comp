#version 450 core
// A re-shot of a block whose form-factor row is stored (gpu/shot_cache.h): the row, made
// by the block's first shot (shot_apply.comp), times its new unshot radiosity. Everything
// a shot computes per receiver - visibility, the polygon or disc form factor, the
// normalisation scale - is in the row, so this adds exactly what that shot would add.
layout(local_size_x = 256) in;
layout(std430, binding = 1) readonly buffer Elems { Elem elems[]; };
layout(std430, binding = 3) buffer Residual { vec4 residual[]; };
layout(std430, binding = 4) buffer Irradiance { vec4 irradiance[]; };
layout(std430, binding = 28) readonly buffer Row { float row[]; };
uniform int u_elem_count;
uniform vec3 u_shooter_radiosity;
void main() {
    int e = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (e >= u_elem_count) return;
    float f = row[e];
    if (f <= 0.0) return;
    vec3 irr = f * u_shooter_radiosity;
    residual[e].rgb += elems[e].rho.rgb * irr;
    irradiance[e].rgb += irr;
}
