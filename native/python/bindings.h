// One registration function per concept; module.cpp calls them in order.
#pragma once

#include <pybind11/pybind11.h>

namespace rb::py_bind {
void bind_errors(pybind11::module_& m);       // bind_core.cpp
void bind_core(pybind11::module_& m);         // Scene, Settings, Solver, Result
void bind_photometry(pybind11::module_& m);   // bind_photometry.cpp
void bind_reference(pybind11::module_& m);    // bind_reference.cpp
}  // namespace rb::py_bind
