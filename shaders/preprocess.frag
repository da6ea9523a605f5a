#version 450 core
// Writes (u, v, triangle, 1): alpha 1 marks an occupied texel (element).
in vec3 v_bary;
flat in int v_tri;
layout(location = 0) out vec4 o_occupancy;
void main() { o_occupancy = vec4(v_bary.y, v_bary.z, float(v_tri), 1.0); }
