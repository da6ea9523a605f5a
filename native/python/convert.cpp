#include "python/convert.h"

#include <cmath>
#include <cstring>

#include "core/errors.h"

namespace rb::py_bind {
namespace {

std::string shape_str(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string want_str(const std::vector<long>& shape) {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + (shape[i] < 0 ? std::string("N") : std::to_string(shape[i]));
    return s + (shape.size() == 1 ? ",)" : ")");
}

py::array as_array(const py::handle& obj, const char* name) {
    py::array a = py::array::ensure(obj);
    if (!a) throw InputError(std::string(name) + " must be array-like");
    return a;
}

}  // namespace

FloatArray as_float_array(const py::handle& obj, const char* name, std::vector<long> shape, bool finite) {
    py::array raw = as_array(obj, name);
    char kind = raw.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        throw InputError(std::string(name) + " must hold real numbers, got dtype " + std::string(py::str(raw.dtype())));
    bool ok = raw.ndim() == py::ssize_t(shape.size());
    for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || raw.shape(i) == shape[i];
    if (!ok) throw InputError(std::string(name) + " must have shape " + want_str(shape) + ", got " + shape_str(raw));
    FloatArray a = FloatArray::ensure(raw);
    if (finite) {
        const float* p = a.data();
        for (py::ssize_t i = 0; i < a.size(); ++i)
            if (!std::isfinite(p[i])) throw InputError(std::string(name) + " contains NaN or Inf (flat index " + std::to_string(i) + ")");
    }
    return a;
}

std::vector<long> as_index_array(const py::handle& obj, const char* name, long columns) {
    py::array raw = as_array(obj, name);
    char kind = raw.dtype().kind();
    if (kind != 'i' && kind != 'u')
        throw InputError(std::string(name) + " must be an integer array, got dtype " + std::string(py::str(raw.dtype())));
    bool ok = columns > 0 ? (raw.ndim() == 2 && raw.shape(1) == columns) : raw.ndim() == 1;
    if (!ok) throw InputError(std::string(name) + " must have shape " + (columns > 0 ? "(N, " + std::to_string(columns) + ")" : std::string("(N,)")) + ", got " + shape_str(raw));
    auto a = py::array_t<long, py::array::c_style | py::array::forcecast>::ensure(raw);
    return std::vector<long>(a.data(), a.data() + a.size());
}

glm::vec3 as_vec3(const py::handle& obj, const char* name) {
    py::array raw = as_array(obj, name);
    if (raw.ndim() == 0) {
        float v = as_float_array(raw.reshape({1}), name, {1}).data()[0];
        return glm::vec3(v);
    }
    auto a = as_float_array(raw, name, {3});
    return {a.data()[0], a.data()[1], a.data()[2]};
}

std::vector<glm::vec3> per_row_rgb(const py::handle& obj, const char* name, size_t n) {
    py::array raw = as_array(obj, name);
    if (raw.ndim() <= 1) return std::vector<glm::vec3>(n, as_vec3(raw, name));
    auto a = as_float_array(raw, name, {long(n), 3});
    return as_vecs<glm::vec3>(a);
}

}  // namespace rb::py_bind
