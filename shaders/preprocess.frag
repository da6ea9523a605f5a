#version 450 core
// Writes the global triangle index into an R32I page cleared to -1: an occupied texel is
// an element. One int per texel keeps the read-back at 4 bytes per texel (issue 10: memory).
// Element positions come from the texel centre on the CPU (elements.cpp), not from
// interpolated attributes.
flat in int v_tri;
layout(location = 0) out int o_triangle;
void main() { o_triangle = v_tri; }
