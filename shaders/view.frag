#version 450 core
// GL_LINEAR sampling of the dilated page: what a renderer using the bake would show.
in vec2 v_uv;
uniform sampler2D u_page;
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(texture(u_page, v_uv).rgb, 1.0); }
