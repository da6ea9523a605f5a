// estimate_memory and fit_texel_density: what a bake would need and the density that fits
// it into an element budget, from the atlas alone (no GPU, nothing allocated).
#include "core/density_fit.h"
#include "core/errors.h"
#include "core/memory_estimate.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace rb::py_bind {

void bind_memory(py::module_& m) {
    m.def("estimate_memory", [](const Scene& scene, const Settings& settings) {
        settings.validate();
        auto sizes = density_tile_sizes(scene, settings);
        const AtlasLayout layout = layout_atlas(scene, settings, sizes);
        const MemoryEstimate e = estimate_memory(scene, settings, layout);
        py::dict d;
        d["triangles"] = e.triangles;
        d["elements"] = e.elements;
        d["coarse_receivers"] = e.coarse_receivers;
        d["device_bytes"] = e.device_bytes;
        d["host_bytes"] = e.host_bytes;
        d["fixed_bytes"] = e.fixed_bytes;
        d["largest_buffer_bytes"] = e.largest_buffer_bytes;
        d["peak_bytes_software"] = e.peak_bytes(true);
        d["peak_bytes_host_of_gpu"] = e.peak_bytes(false);
        d["available_host_bytes"] = available_host_bytes();
        return d;
    }, py::arg("scene"), py::arg("settings"),
       "What a bake of this scene would need, estimated from its atlas before anything is allocated "
       "(no GPU used). peak_bytes_software: the process's growth on llvmpipe, whose GPU buffers are host "
       "memory; peak_bytes_host_of_gpu: the host's share on a hardware GPU, device_bytes on the GPU.");

    m.def("fit_texel_density", [](const Scene& scene, const Settings& settings, long long max_elements) {
        settings.validate();
        if (max_elements <= 0)
            throw InputError("fit_texel_density: max_elements must be > 0, got " + std::to_string(max_elements));
        const DensityFit f = fit_texel_density(scene, settings, size_t(max_elements));
        py::dict d;
        d["texels_per_metre"] = f.texels_per_metre;
        d["elements"] = f.elements;
        d["unfitted_elements"] = f.unfitted_elements;
        d["at_floor"] = f.at_floor;
        return d;
    }, py::arg("scene"), py::arg("settings"), py::arg("max_elements"),
       "The largest texels_per_metre (to 1%) whose atlas has at most max_elements, where the settings' "
       "own layout (their tiles, no density set) has more; texels_per_metre 0 where it fits as it is or "
       "the settings already set a density. at_floor: every tile at min_tile_size and still over the "
       "budget (the density that keeps them all smallest). unfitted_elements: the settings' own count.");
}

}  // namespace rb::py_bind
