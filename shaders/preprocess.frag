#version 450 core
// Writes (0, 0, triangle, 1): alpha 1 marks an occupied texel (element). Element positions
// come from the texel centre on the CPU (elements.cpp), not from interpolated attributes.
flat in int v_tri;
layout(location = 0) out vec4 o_occupancy;
void main() { o_occupancy = vec4(0.0, 0.0, float(v_tri), 1.0); }
