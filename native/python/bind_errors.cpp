#include "core/errors.h"
#include "python/bindings.h"

namespace rb::py_bind {

void bind_errors(pybind11::module_& m) {
    namespace py = pybind11;
    static py::exception<PhotometryError> phot(m, "PhotometryError", PyExc_ValueError);
    static py::exception<GpuError> gpu(m, "GpuError", PyExc_RuntimeError);
    static py::exception<MemoryLimitError> memory(m, "MemoryLimitError", PyExc_MemoryError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const PhotometryError& e) {
            py::object cls = py::reinterpret_borrow<py::object>(phot.ptr());
            py::object err = cls(e.what());
            err.attr("file") = e.file();
            err.attr("line") = e.line();
            PyErr_SetObject(phot.ptr(), err.ptr());
        } catch (const MemoryLimitError& e) {
            PyErr_SetString(memory.ptr(), e.what());
        } catch (const GpuError& e) {
            PyErr_SetString(gpu.ptr(), e.what());
        }
    });
}

}  // namespace rb::py_bind
