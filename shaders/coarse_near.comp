#version 450 core
// Receiver hierarchy: lists the fine elements of every coarse receiver that
// receiver_cull.comp found too near the shooter (-1), for gather.comp to evaluate one by
// one. Runs over the coarse receivers only: no pass over every fine element (the coarse
// values go on through coarse_acc and coarse_flush.comp where the fine elements are read,
// shot_apply.comp's where a shot stores a row).
layout(local_size_x = 256) in;
layout(std430, binding = 15) readonly buffer CoarseFactors { float coarse_ff[]; };
layout(std430, binding = 17) buffer List { uint list_count; uint list_pad[3]; int list[]; };
layout(std430, binding = 19) readonly buffer CoarseMembers { int coarse_members[]; };
layout(std430, binding = 20) readonly buffer CoarseRanges { ivec2 coarse_ranges[]; };
uniform int u_coarse_count;
void main() {
    int c = int(gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x);
    if (c >= u_coarse_count || coarse_ff[c] >= 0.0) return;
    ivec2 r = coarse_ranges[c];
    uint at = atomicAdd(list_count, uint(r.y));
    for (int i = 0; i < r.y; ++i) list[at + uint(i)] = coarse_members[r.x + i];
}
