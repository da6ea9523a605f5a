#version 450 core
// Depth is written by the rasteriser (nearest surface); the colour says whether that surface
// turns its front (receiving) side to the shooter: energy reaching a back face is absorbed,
// so only front faces count towards the coverage a shot is normalised to (shot_sum.comp).
in vec3 t_world;
in vec3 t_normal;
uniform vec3 u_origin;
layout(location = 0) out float o_front;
void main() { o_front = dot(t_normal, u_origin - t_world) > 0.0 ? 1.0 : 0.0; }
