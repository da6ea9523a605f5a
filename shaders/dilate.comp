#version 450 core
// Paper 3.1 post-process: empty texels next to filled ones of the same tile get the mean of
// those neighbours, so GL_LINEAR display sampling never blends in black. Run twice
// (ping-pong); the texels it makes are for display only, never part of the solve.
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = 0) uniform readonly image2D u_src;
layout(rgba32f, binding = 1) uniform writeonly image2D u_dst;
layout(r32i, binding = 2) uniform readonly iimage2D u_owner;  // tile's triangle, -1 outside tiles
uniform int u_size;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= u_size || p.y >= u_size) return;
    vec4 c = imageLoad(u_src, p);
    int owner = imageLoad(u_owner, p).r;
    if (c.a > 0.0 || owner < 0) {
        imageStore(u_dst, p, c);
        return;
    }
    vec3 sum = vec3(0.0);
    float n = 0.0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 q = p + ivec2(dx, dy);
            if (q.x < 0 || q.y < 0 || q.x >= u_size || q.y >= u_size) continue;
            if (imageLoad(u_owner, q).r != owner) continue;
            vec4 s = imageLoad(u_src, q);
            if (s.a > 0.0) { sum += s.rgb; n += 1.0; }
        }
    imageStore(u_dst, p, n > 0.0 ? vec4(sum / n, 1.0) : vec4(0.0));
}
