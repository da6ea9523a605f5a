#version 450 core
// Paper 3 preprocessing: every triangle drawn into its tile (orthographic, page texel space).
layout(std430, binding = 0) readonly buffer TileCorners { vec4 corners[]; };  // xy page texel, z tri
uniform vec2 u_page_size;
flat out int v_tri;
void main() {
    vec4 c = corners[gl_VertexID];
    v_tri = int(c.z);
    gl_Position = vec4(c.xy / u_page_size * 2.0 - 1.0, 0.0, 1.0);
}
