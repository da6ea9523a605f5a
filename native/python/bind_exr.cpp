// write_exr / read_exr: the add-on writes its lightmap files from the float data it samples
// from the Result, so what lands on disk is the solver's linear values (Blender's
// Image.save() would display-encode and clip them).
#include <cstring>
#include <map>
#include <string>

#include "core/errors.h"
#include "io/exr_writer.h"
#include "python/bindings.h"
#include "python/convert.h"

#include <pybind11/stl.h>

namespace rb::py_bind {

namespace {

void write_image(const std::string& path, const py::handle& image, bool half, const std::string& compression,
                 const std::map<std::string, std::string>& metadata) {
    // Non-finite texels are refused here: a NaN in a lightmap is a bug upstream, not data.
    auto a = as_float_array(image, "image", {-1, -1, -1});
    const long h = long(a.shape(0)), w = long(a.shape(1)), c = long(a.shape(2));
    if (c != 3 && c != 4) throw InputError("image must have 3 or 4 channels, got " + std::to_string(c));
    if (h <= 0 || w <= 0) throw InputError("image must have at least one pixel");
    std::vector<float> rgba(size_t(h) * size_t(w) * 4, 1.0f);
    for (size_t i = 0; i < size_t(h) * size_t(w); ++i)
        for (long k = 0; k < c; ++k) rgba[i * 4 + k] = a.data()[i * c + k];
    ExrOptions options;
    options.half = half;
    options.compression = compression;
    py::gil_scoped_release release;
    write_exr(path, int(w), int(h), rgba, nullptr, metadata, options);
}

py::tuple read_image(const std::string& path) {
    int w = 0, h = 0;
    std::map<std::string, std::string> metadata;
    std::vector<float> rgba;
    {
        py::gil_scoped_release release;
        rgba = read_exr(path, w, h, &metadata);
    }
    py::array_t<float> a({py::ssize_t(h), py::ssize_t(w), py::ssize_t(4)});
    std::memcpy(a.mutable_data(), rgba.data(), rgba.size() * sizeof(float));
    py::dict md;
    for (const auto& [k, v] : metadata) md[py::str(k)] = py::str(v);
    return py::make_tuple(a, md);
}

}  // namespace

void bind_exr(py::module_& m) {
    m.def("write_exr", &write_image, py::arg("path"), py::arg("image"), py::arg("half") = false,
          py::arg("compression") = "zip", py::arg("metadata") = std::map<std::string, std::string>{},
          "Writes a linear float image (H, W, 3|4), row 0 = bottom, as an OpenEXR file (written "
          "to a temporary and renamed into place). half=True stores 16-bit floats; compression "
          "'zip', 'piz' or 'none' (all lossless).");
    m.def("read_exr", &read_image, py::arg("path"),
          "(rgba (H, W, 4) float32 with row 0 = bottom, metadata dict incl. 'exr:compression' and "
          "'exr:pixel_type').");
}

}  // namespace rb::py_bind
