// radbake_core.reference_solve: the CPU double-precision reference solver (ground truth for
// tests and benchmarks). Thin: converts numpy at the boundary, validates shapes with messages
// naming the argument, releases the GIL while solving and gathering.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "core/errors.h"
#include "python/bindings.h"
#include "reference/reference_solver.h"

namespace py = pybind11;

namespace rb::py_bind {

namespace {

using Solver = reference::ReferenceSolver;

std::vector<int> to_triangle_ids(const py::object& obj) {
    py::array raw = py::array::ensure(obj);
    if (!raw) throw InputError("triangle_ids must be array-like of integers");
    if (raw.size() > 0 && raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u')
        throw InputError("triangle_ids must be integers, got dtype " +
                         std::string(py::str(raw.dtype())));
    auto ids = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(raw);
    if (!ids || ids.ndim() != 1)
        throw InputError("triangle_ids must have shape (K,), got ndim " + std::to_string(raw.ndim()));
    std::vector<int> out(ids.size());
    for (py::ssize_t k = 0; k < ids.size(); ++k) {
        const long long v = ids.data()[k];
        if (v < 0 || v > 0x7fffffff)
            throw InputError("triangle_ids[" + std::to_string(k) + "] = " + std::to_string(v) +
                             " out of range");
        out[k] = int(v);
    }
    return out;
}

std::vector<glm::dvec2> to_barycentrics(
    const py::array_t<double, py::array::c_style | py::array::forcecast>& b, size_t count) {
    if (b.ndim() != 2 || b.shape(1) != 2 || size_t(b.shape(0)) != count)
        throw InputError("barycentrics must have shape (" + std::to_string(count) +
                         ", 2) to match triangle_ids");
    std::vector<glm::dvec2> out(count);
    for (size_t k = 0; k < count; ++k) out[k] = glm::dvec2(b.data()[2 * k], b.data()[2 * k + 1]);
    return out;
}

py::array_t<double> to_numpy(const std::vector<glm::dvec3>& v) {
    py::array_t<double> out({py::ssize_t(v.size()), py::ssize_t(3)});
    double* p = out.mutable_data();
    for (size_t k = 0; k < v.size(); ++k)
        for (int c = 0; c < 3; ++c) p[3 * k + c] = v[k][c];
    return out;
}

// Shared body of sample / sample_irradiance.
py::array_t<double> query(const Solver& s, int mesh_id, const py::object& triangle_ids,
                          const py::array_t<double, py::array::c_style | py::array::forcecast>& bary,
                          bool irradiance) {
    const std::vector<int> ids = to_triangle_ids(triangle_ids);
    const std::vector<glm::dvec2> b = to_barycentrics(bary, ids.size());
    std::vector<glm::dvec3> out;
    {
        py::gil_scoped_release release;
        out = irradiance ? s.irradiance(mesh_id, ids, b) : s.radiosity(mesh_id, ids, b);
    }
    return to_numpy(out);
}

py::tuple rgb(const glm::dvec3& v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict stats_dict(const reference::ReferenceStats& st) {
    py::dict d;
    d["emitted_power"] = rgb(st.emitted_power);
    d["absorbed_power"] = rgb(st.absorbed_power);
    d["sweeps"] = st.sweeps;
    d["residual"] = st.residual;
    d["error_bound"] = st.error_bound;
    d["converged"] = st.converged;
    d["elements"] = st.elements;
    d["triangles"] = st.triangles;
    d["skipped_triangles"] = st.skipped_triangles;
    d["form_factors"] = st.form_factors;
    py::dict seconds;
    seconds["form_factors"] = st.seconds_form_factors;
    seconds["solve"] = st.seconds_solve;
    seconds["total"] = st.seconds;
    d["seconds"] = seconds;
    return d;
}

std::shared_ptr<Solver> reference_solve(const Scene& scene, int subdivisions, int source_samples,
                                        double tolerance, bool photometric, int max_sweeps) {
    reference::ReferenceSettings settings;
    settings.subdivisions = subdivisions;
    settings.source_samples = source_samples;
    settings.tolerance = tolerance;
    settings.photometric = photometric;
    settings.max_sweeps = max_sweeps;
    auto solver = std::make_shared<Solver>(scene, settings);  // copies and validates the scene
    py::gil_scoped_release release;
    solver->solve();
    return solver;
}

}  // namespace

void bind_reference(py::module_& m) {
    py::class_<Solver, std::shared_ptr<Solver>>(m, "ReferenceSolution",
        "Converged CPU double-precision reference solution (see reference_solve).")
        .def("sample",
             [](const Solver& s, int mesh_id, const py::object& ids,
                const py::array_t<double, py::array::c_style | py::array::forcecast>& bary) {
                 return query(s, mesh_id, ids, bary, false);
             },
             py::arg("mesh_id"), py::arg("triangle_ids"), py::arg("barycentrics"),
             "Radiosity (K,3) float64 W/m² by final gather at exact points; barycentrics (K,2) "
             "= (u, v), point = (1-u-v)·p0 + u·p1 + v·p2.")
        .def("sample_irradiance",
             [](const Solver& s, int mesh_id, const py::object& ids,
                const py::array_t<double, py::array::c_style | py::array::forcecast>& bary) {
                 return query(s, mesh_id, ids, bary, true);
             },
             py::arg("mesh_id"), py::arg("triangle_ids"), py::arg("barycentrics"),
             "Incident irradiance (K,3) float64 W/m² (everything arriving, before ρ).")
        .def_property_readonly("stats", [](const Solver& s) { return stats_dict(s.stats()); });

    m.def("reference_solve", &reference_solve, py::arg("scene"), py::arg("subdivisions") = 8,
          py::arg("source_samples") = 16, py::arg("tolerance") = 1e-10,
          py::arg("photometric") = false, py::arg("max_sweeps") = 10000,
          "Solve `scene` with the CPU reference solver: every triangle refined into "
          "subdivisions² constant elements, point-to-element form factors by quadrature with "
          "source_samples cells and one visibility ray each, Gauss–Seidel to `tolerance` "
          "(relative max-norm error bound). Small scenes only.");
}

}  // namespace rb::py_bind
