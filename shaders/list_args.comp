#version 450 core
// Indirect dispatch arguments for a list built on the GPU (gather.comp over the near list):
// no read-back, so the loop does not wait for the GPU. 2-D like dispatch_1d (x <= 65535).
layout(local_size_x = 1) in;
layout(std430, binding = 17) buffer NearList { uint near_count; uint near_pad[3]; int near_list[]; };
layout(std430, binding = 18) writeonly buffer Args { uint args[3]; };
uniform int u_local;
void main() {
    uint groups = (near_count + uint(u_local) - 1u) / uint(u_local);
    uint gx = min(groups, 65535u);
    args[0] = gx;
    args[1] = gx > 0u ? (groups + gx - 1u) / gx : 0u;
    args[2] = 1u;
}
