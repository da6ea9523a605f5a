// Python face of native/photometry: class Photometry (read-only, numpy out) and the loaders.
// Errors: rb::PhotometryError propagates; bind_errors (bind_core.cpp) maps it to
// radbake_core.PhotometryError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "photometry/photometry.h"
#include "python/bindings.h"

namespace py = pybind11;

namespace rb::py_bind {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> to_numpy(const std::vector<double>& v) {
    py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), out.mutable_data());
    return out;
}

py::array_t<double> candela_grid(const Photometry& p) {
    const auto nc = static_cast<py::ssize_t>(p.c_deg.size());
    const auto ng = static_cast<py::ssize_t>(p.gamma_deg.size());
    py::array_t<double> out({nc, ng});
    std::copy(p.candela.begin(), p.candela.end(), out.mutable_data());
    return out;
}

py::array_t<float> ldt_image(const Photometry& p) {
    const auto& t = p.ldt;
    py::array_t<float> out({static_cast<py::ssize_t>(t.height), static_cast<py::ssize_t>(t.width)});
    std::copy(t.values.begin(), t.values.end(), out.mutable_data());
    return out;
}

// Broadcasts c and gamma (numpy rules) and samples like the GPU does.
py::array_t<double> intensity(const Photometry& p, const DoubleArray& c, const DoubleArray& g) {
    py::object np = py::module_::import("numpy");
    py::tuple b = np.attr("broadcast_arrays")(c, g);
    const DoubleArray cb = DoubleArray::ensure(np.attr("ascontiguousarray")(b[0]));
    const DoubleArray gb = DoubleArray::ensure(np.attr("ascontiguousarray")(b[1]));
    if (!cb || !gb) throw py::value_error("intensity: c_deg and gamma_deg must be numeric arrays");
    std::vector<py::ssize_t> shape(cb.shape(), cb.shape() + cb.ndim());
    py::array_t<double> out(shape);
    const double* pc = cb.data();
    const double* pg = gb.data();
    double* po = out.mutable_data();
    const py::ssize_t n = cb.size();
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < n; ++i) po[i] = p.intensity(pc[i], pg[i]);
    }
    return out;
}

}  // namespace

void bind_photometry(py::module_& m) {
    py::class_<Photometry, std::shared_ptr<Photometry>>(m, "Photometry",
                           "Photometric distribution on the full C-gamma grid (candela) and its "
                           "light distribution texture (paper 3.2).")
        .def_readonly("source", &Photometry::source)
        .def_readonly("format", &Photometry::format)
        .def_property_readonly("c_deg", [](const Photometry& p) { return to_numpy(p.c_deg); })
        .def_property_readonly("gamma_deg",
                               [](const Photometry& p) { return to_numpy(p.gamma_deg); })
        .def_property_readonly("candela", &candela_grid, "(n_c, n_gamma) candela")
        .def_readonly("max_candela", &Photometry::max_candela)
        .def_readonly("declared_lumens", &Photometry::declared_lumens,
                      "lamp lumens the file declares; < 0 for absolute photometry")
        .def_readonly("light_output_ratio", &Photometry::light_output_ratio)
        .def_readonly("warnings", &Photometry::warnings)
        .def_readonly("keywords", &Photometry::keywords)
        .def_property_readonly("integrated_lumens", &Photometry::integrated_lumens)
        .def_property_readonly("ldt", &ldt_image, "(height = C, width = gamma) float32 / Imax")
        .def_property_readonly("ldt_gamma_max", [](const Photometry& p) { return p.ldt.gamma_max; })
        .def_property_readonly("ldt_imax", [](const Photometry& p) { return p.ldt.imax; })
        .def("intensity", &intensity, py::arg("c_deg"), py::arg("gamma_deg"),
             "Candela towards (C, gamma) in degrees, bilinear on the LDT exactly as GL_LINEAR; "
             "broadcasts numpy arrays.")
        .def("raw_intensity", py::vectorize(&Photometry::raw_intensity), py::arg("c_deg"),
             py::arg("gamma_deg"))
        .def("__repr__", [](const Photometry& p) {
            return "<Photometry " + p.format + " '" + p.source + "' " +
                   std::to_string(p.c_deg.size()) + "x" + std::to_string(p.gamma_deg.size()) + ">";
        });

    m.def("load_photometry", &load_photometry, py::arg("path"),
          "Reads an EULUMDAT (.ldt) or IES LM-63 (.ies) file.");
    m.def("parse_eulumdat", &parse_eulumdat, py::arg("text"), py::arg("name") = "<memory>");
    m.def("parse_ies", &parse_ies, py::arg("text"), py::arg("name") = "<memory>",
          py::arg("directory") = ".");
}

}  // namespace rb::py_bind
