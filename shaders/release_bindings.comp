#version 450 core
// Does nothing (its one storage buffer is never written). Dispatched after buffers are
// deleted (Engine::release): Mesa hands the driver its changed storage-buffer bindings at the
// next dispatch, and until then llvmpipe holds the deleted buffers' storage (host memory)
// bound (issue 10: the peak of the read-back at the end of a bake). Measured the same with
// and without the buffer.
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Unused { uint unused[]; };
uniform uint u_never = 0xffffffffu;
void main() {
    if (gl_GlobalInvocationID.x == u_never) unused[0] = 0u;
}
