// One registration function per concept; module.cpp calls them in order.
#pragma once

#include <pybind11/pybind11.h>

namespace rb::py_bind {
void bind_errors(pybind11::module_& m);       // bind_errors.cpp: ValueError, PhotometryError, GpuError
void bind_photometry(pybind11::module_& m);   // bind_photometry.cpp
void bind_scene(pybind11::module_& m);        // bind_scene.cpp: Scene and its add_* methods
void bind_solver(pybind11::module_& m);       // bind_solver.cpp: Settings, Solver, Result, bake
void bind_memory(pybind11::module_& m);       // bind_memory.cpp: estimate_memory, fit_texel_density
void bind_reference(pybind11::module_& m);    // bind_reference.cpp
void bind_exr(pybind11::module_& m);          // bind_exr.cpp: write_exr, read_exr
}  // namespace rb::py_bind
