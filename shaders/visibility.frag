#version 450 core
// Depth only: the rasteriser writes the interpolated depth of the nearest surface.
void main() {}
