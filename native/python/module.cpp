// radbake_core: the Python face of the GPU radiosity core. Thin: converts, validates,
// releases the GIL while the GPU works.
#include "python/bindings.h"

PYBIND11_MODULE(radbake_core, m) {
    m.doc() = "GPU progressive radiosity on triangle meshes (RadBake core)";
    m.attr("__version__") = "0.1.0";
    rb::py_bind::bind_errors(m);
    rb::py_bind::bind_photometry(m);
    rb::py_bind::bind_scene(m);
    rb::py_bind::bind_solver(m);
    rb::py_bind::bind_memory(m);
    rb::py_bind::bind_reference(m);
    rb::py_bind::bind_exr(m);
}
