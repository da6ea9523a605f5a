// numpy <-> C++ at the module boundary (DESIGN.md habit 4): shapes, dtypes and values are
// checked here with messages that name the argument; InputError becomes ValueError.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace rb::py_bind {

namespace py = pybind11;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A float array of the given shape (-1 = any) from any real numeric input; rejects other
// dtypes, wrong shapes and (when finite is set) NaN/Inf.
FloatArray as_float_array(const py::handle& obj, const char* name, std::vector<long> shape, bool finite = true);
std::vector<long> as_index_array(const py::handle& obj, const char* name, long columns);

// Either one colour (3,) broadcast to n rows, or (n, 3).
std::vector<glm::vec3> per_row_rgb(const py::handle& obj, const char* name, size_t n);
glm::vec3 as_vec3(const py::handle& obj, const char* name);

template <class T>
std::vector<T> as_vecs(const FloatArray& a) {
    std::vector<T> out(a.size() / T::length());
    std::memcpy(out.data(), a.data(), out.size() * sizeof(T));
    return out;
}

}  // namespace rb::py_bind
