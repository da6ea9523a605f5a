// Settings, Solver (background worker with its own EGL context), Result, bake(), gpu_info().
#include <chrono>
#include <climits>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include <pybind11/stl.h>

#include "core/errors.h"
#include "core/memory_estimate.h"
#include "core/result.h"
#include "gpu/preview_render.h"
#include "gpu/solver.h"
#include "io/exr_writer.h"
#include "io/preview.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace rb::py_bind {
namespace {

py::dict stats_dict(const Stats& s) {
    py::dict d, sec, gpu, effects;
    d["iterations"] = s.iterations;
    d["triangles"] = s.triangles;
    d["skipped_triangles"] = s.skipped_triangles;
    d["memory_estimate_bytes"] = s.memory_estimate_bytes;
    d["memory_estimate_device_bytes"] = s.memory_estimate_device_bytes;
    d["refinement_stopped"] = s.refinement_stopped;
    d["warnings"] = s.warnings;
    d["capture"] = s.capture;
    d["elements"] = s.elements;
    d["texel_size_m"] = py::make_tuple(s.texel_min_m, s.texel_median_m, s.texel_max_m);  // min, median, max
    d["shooter_elements"] = s.shooter_elements;
    d["element_updates"] = s.element_updates;
    d["shot_fraction"] = s.shot_fraction;
    d["unshot_fraction"] = s.emitted_power > 0 ? s.unshot_power / s.emitted_power : 0.0;
    d["stop_reason"] = s.stop_reason;
    d["emitted_power"] = s.emitted_power;
    d["unshot_power"] = s.unshot_power;
    d["absorbed_power"] = s.absorbed_power;
    d["arrived_power"] = s.arrived_power;
    d["sun_map_resolution"] = s.sun_map_resolution;
    d["cluster_splits"] = s.cluster_splits;
    d["cluster_runs"] = s.cluster_runs;
    d["ambient"] = py::make_tuple(s.ambient.x, s.ambient.y, s.ambient.z);
    d["units"] = s.units;
    d["estimated_error"] = s.estimated_error;
    d["region_error"] = s.region_error;
    py::list regions;
    for (const auto& r : s.regions) regions.append(py::make_tuple(r.error, r.area, r.centre.x, r.centre.y, r.centre.z));
    d["regions"] = regions;
    d["region_checks"] = s.region_checks;
    d["shot_target"] = s.shot_target;
    d["mean_radiosity"] = s.mean_radiosity;
    sec["setup"] = s.setup_s;
    sec["solve"] = s.solve_s;
    sec["post"] = s.post_s;
    sec["subdivision"] = s.subdivision_s;
    d["refined_triangles"] = s.refined_triangles;
    d["penumbra_resolved"] = s.penumbra_resolved;
    d["refine_capped"] = s.refine_capped;
    d["max_level"] = s.max_level;
    d["clusters"] = s.clusters;
    d["cluster_shots"] = s.cluster_shots;
    d["buried_cluster_points"] = s.buried_cluster_points;
    d["readbacks"] = s.readbacks;
    d["selections"] = s.selections;
    d["coarse_receivers"] = s.coarse_receivers;
    d["subgroup_lists"] = s.subgroup_lists;
    d["receiver_levels"] = s.receiver_levels;
    d["emitter_probes"] = s.emitter_probes;
    d["coarse_reshots"] = s.coarse_reshots;
    d["replayed_shots"] = s.replayed_shots;
    d["shot_cache_rows"] = s.shot_cache_rows;
    d["shot_cache_bytes"] = s.shot_cache_bytes;
    d["coarse_updates"] = s.coarse_updates;
    py::dict phase;
    for (const auto& [k, v] : s.phase_s) phase[k.c_str()] = v;
    sec["gpu_phases"] = phase;
    d["seconds"] = sec;
    for (const auto& [k, v] : s.gpu) gpu[k.c_str()] = v;
    d["gpu"] = gpu;
    for (const auto& e : s.effects) {
        py::dict one;
        one["on"] = e.on;
        one["reason"] = e.reason;
        effects[e.name.c_str()] = one;
    }
    d["effects"] = effects;
    return d;
}

py::dict progress_dict(const gpu::Progress& p) {
    py::dict d;
    d["iteration"] = p.iteration;
    d["convergence"] = p.convergence;
    d["convergence_shown"] = p.convergence_shown;
    d["elapsed_s"] = p.elapsed_s;
    d["done"] = p.done;
    d["running"] = p.running;
    d["stop_reason"] = p.stop_reason;
    d["error"] = p.error;
    d["last_shooter"] = py::make_tuple(p.last_mesh, p.last_index);
    d["shot"] = p.shot;
    d["shots"] = p.shots;
    d["setting_up"] = p.setting_up;
    d["shot_target"] = p.shot_target;
    d["region_error"] = p.region_error;
    return d;
}

const std::vector<TriangleTile>& tiles_of(const Result& r, int mesh) {
    if (mesh < 0 || mesh >= int(r.layout.tiles.size()))
        throw InputError("mesh_id " + std::to_string(mesh) + " is not a mesh of this result");
    return r.layout.tiles[mesh];
}

py::array_t<float> sample(const Result& r, int mesh, const py::handle& tris, const py::handle& bary, bool irr,
                          bool seamless) {
    auto t = as_index_array(tris, "triangle_ids", 0);
    auto b = as_float_array(bary, "barycentrics", {long(t.size()), 2});
    std::vector<int> ti(t.size());
    for (size_t k = 0; k < t.size(); ++k) {
        // Checked before narrowing: 2^32 would otherwise become triangle 0.
        if (t[k] < 0 || t[k] > std::numeric_limits<int>::max())
            throw InputError("triangle_ids[" + std::to_string(k) + "] = " + std::to_string(t[k]) + " is out of range");
        ti[k] = int(t[k]);
    }
    const auto bc = as_vecs<glm::vec2>(b);
    std::vector<glm::vec3> out;
    {
        py::gil_scoped_release release;  // makes the page images it reads (CPU work)
        out = r.sample(mesh, ti, bc, irr, seamless);
    }
    py::array_t<float> a({py::ssize_t(out.size()), py::ssize_t(3)});
    std::memcpy(a.mutable_data(), out.data(), out.size() * sizeof(glm::vec3));
    return a;
}

// Waits with the GIL released, in slices, checking Python's signals between them: Ctrl-C
// (KeyboardInterrupt) cancels the solve, waits for it to stop and raises. A wait that held
// the GIL released to its end could not be interrupted at all. Returns whether done.
bool wait_interruptibly(gpu::Solver& s, double timeout_s) {
    constexpr double k_slice_s = 0.1;
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
        const double left = timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        bool done;
        {
            py::gil_scoped_release release;
            done = s.wait(left > 0.0 ? std::min(k_slice_s, left) : 0.0);  // NaN: once, at once
        }
        if (done || !(left > k_slice_s)) return done;
        if (PyErr_CheckSignals() != 0) {
            s.cancel();
            {
                py::gil_scoped_release release;
                s.wait(1e7);  // the running iteration ends, then the worker stops
            }
            throw py::error_already_set();
        }
    }
}

// Runs the solve to the end interruptibly (in the background, waited for in slices), then
// returns its Result.
std::shared_ptr<Result> result_interruptibly(gpu::Solver& s) {
    if (!s.progress().done) {
        s.start();
        wait_interruptibly(s, std::numeric_limits<double>::infinity());
    }
    py::gil_scoped_release release;
    return s.result();
}

// result.pages / result.irradiance_pages: a sequence that makes each page image when it is
// indexed (Result::page_image), so reading one page never copies all of them.
struct PageSequence {
    std::shared_ptr<const Result> result;
    bool irradiance = false;
};

py::array_t<float> page_array(const Result& r, long index, bool irr) {
    const long n = long(r.pages.size());
    if (index < 0) index += n;
    if (index < 0 || index >= n) throw py::index_error("page index out of range");
    std::vector<float> img;
    {
        py::gil_scoped_release release;
        img = r.page_image(int(index), irr);
    }
    const py::ssize_t s = r.pages[size_t(index)].size;
    py::array_t<float> a({s, s, py::ssize_t(4)});
    std::memcpy(a.mutable_data(), img.data(), img.size() * sizeof(float));
    return a;
}

// None: the planner decides (Switch::Auto); True / False force the effect on / off.
Switch switch_arg(const char* name, const py::object& v) {
    if (v.is_none()) return Switch::Auto;
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? Switch::On : Switch::Off;
    throw InputError(std::string(name) + " must be None (the planner decides), True or False, got " +
                     py::repr(v).cast<std::string>());
}

// A yes/no setting: True or False (numpy's bool too), nothing else. pybind11's bool cast took
// None as False and 2 as True (issue 14: neighbour_check=None silently turned the test off).
bool bool_arg(const char* name, const py::object& v) {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
    const py::handle type = py::type::of(v);
    const std::string module = py::str(type.attr("__module__")).cast<std::string>();
    const std::string type_name = py::str(type.attr("__name__")).cast<std::string>();
    if (module == "numpy" && (type_name == "bool_" || type_name == "bool"))  // numpy 1.x bool_, 2.x bool
        return v.attr("__bool__")().cast<bool>();
    throw InputError(std::string(name) + " must be True or False, got " + py::repr(v).cast<std::string>());
}

py::object switch_value(Switch s) {
    if (s == Switch::Auto) return py::none();
    return py::bool_(s == Switch::On);
}

// A whole number for a Settings field: a Python int (or numpy integer), not a bool, a float
// or a string; the error names the field (pybind11's own cast error dumped the whole
// signature of Settings(...) instead).
int int_arg(const char* name, const py::object& v) {
    if (!py::isinstance<py::bool_>(v) && py::hasattr(v, "__index__")) {
        const long long x = v.attr("__index__")().cast<long long>();
        if (x < INT_MIN || x > INT_MAX)
            throw InputError(std::string("Settings.") + name + " is out of range: " + std::to_string(x));
        return int(x);
    }
    throw InputError(std::string("Settings.") + name + " must be an integer, got " +
                     py::repr(v).cast<std::string>());
}

// A number for a Settings field: int or float (numpy's too), not a bool or a string.
double float_arg(const char* name, const py::object& v) {
    if (!py::isinstance<py::bool_>(v) && (py::hasattr(v, "__float__") || py::hasattr(v, "__index__")) &&
        !py::isinstance<py::str>(v))
        return v.attr("__float__")().cast<double>();
    throw InputError(std::string("Settings.") + name + " must be a number, got " +
                     py::repr(v).cast<std::string>());
}

std::string str_arg(const char* name, const py::object& v) {
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    throw InputError(std::string("Settings.") + name + " must be a string, got " + py::repr(v).cast<std::string>());
}

Settings make_settings(const py::kwargs& kw) {
    // Every field below is looked up once by name; a keyword none of them took is unknown
    // (one list of the fields: these lookups).
    std::set<std::string> taken;
    auto get = [&](const char* name) -> py::object {
        if (!kw.contains(name)) return py::object();
        taken.insert(name);
        return py::object(kw[name]);
    };
    Settings s;
    auto set_int = [&](const char* name, int& field) { if (auto v = get(name)) field = int_arg(name, v); };
    auto set_float = [&](const char* name, double& field) { if (auto v = get(name)) field = float_arg(name, v); };
    auto set_bool = [&](const char* name, bool& field) { if (auto v = get(name)) field = bool_arg(name, v); };
    auto set_switch = [&](const char* name, Switch& field) { if (auto v = get(name)) field = switch_arg(name, v); };
    set_int("tile_size", s.tile_size);
    set_int("shoot_level", s.shoot_level);
    set_int("max_page_size", s.max_page_size);
    set_int("max_iterations", s.max_iterations);
    set_float("target_convergence", s.target_convergence);
    set_bool("region_check", s.region_check);
    if (auto v = get("time_limit_s")) s.time_limit_s = v.is_none() ? 0.0 : float_arg("time_limit_s", v);
    set_int("visibility_resolution", s.visibility_resolution);
    set_float("depth_tolerance", s.depth_tolerance);
    set_bool("neighbour_check", s.neighbour_check);
    set_bool("ambient", s.ambient);
    if (auto v = get("units")) {
        const std::string units = str_arg("units", v);
        if (units == "radiometric") s.units = Units::Radiometric;
        else if (units == "photometric") s.units = Units::Photometric;
        else throw InputError("units must be 'radiometric' or 'photometric', got '" + units + "'");
    }
    if (auto v = get("form_factor")) {
        const std::string ff = str_arg("form_factor", v);
        if (ff == "polygon") s.form_factor = FormFactor::Polygon;
        else if (ff == "disc") s.form_factor = FormFactor::Disc;
        else throw InputError("form_factor must be 'polygon' or 'disc', got '" + ff + "'");
    }
    set_int("dilation_passes", s.dilation_passes);
    set_float("disc_weight", s.disc_weight);
    set_float("texels_per_metre", s.texels_per_metre);
    set_int("min_tile_size", s.min_tile_size);
    set_int("max_tile_size", s.max_tile_size);
    set_int("subdivision_levels", s.subdivision_levels);
    set_int("refine_max_tile", s.refine_max_tile);
    set_float("subdivision_lower", s.subdivision_lower);
    set_float("subdivision_upper", s.subdivision_upper);
    set_bool("subdivision_reflected", s.subdivision_reflected);
    set_switch("normalize_shots", s.normalize_shots);
    set_switch("shooter_clusters", s.shooter_clusters);
    set_int("cluster_cells", s.cluster_cells);
    set_int("cluster_splits", s.cluster_splits);
    set_int("emitter_blocks", s.emitter_blocks);
    set_bool("emitter_blocks_cap", s.emitter_blocks_cap);
    set_switch("receiver_hierarchy", s.receiver_hierarchy);
    set_switch("batched_selection", s.batched_selection);
    set_int("receiver_level", s.receiver_level);
    set_bool("receiver_world_size", s.receiver_world_size);
    set_bool("coarse_reshots", s.coarse_reshots);
    set_int("shot_cache_mb", s.shot_cache_mb);
    set_int("memory_limit_mb", s.memory_limit_mb);
    set_float("merge_tolerance", s.merge_tolerance);
    set_int("reflected_resolution", s.reflected_resolution);
    set_bool("match_normal_maps", s.match_normal_maps);
    for (const auto& item : kw) {
        const std::string key = py::str(item.first).cast<std::string>();
        if (!taken.count(key)) throw InputError("Settings has no field '" + key + "'");
    }
    s.validate();
    return s;
}

}  // namespace

void bind_solver(py::module_& m) {
    m.def("gpu_info", [] {
        gpu::GpuInfo i;
        {
            py::gil_scoped_release release;
            i = gpu::query_gpu_info();
        }
        py::dict d;
        d["vendor"] = i.vendor;
        d["renderer"] = i.renderer;
        d["version"] = i.version;
        d["device_index"] = i.device_index;
        d["device_count"] = i.device_count;
        d["software"] = i.software;
        d["max_storage_block_bytes"] = i.max_storage_block_bytes;
        d["free_device_bytes"] = i.free_device_bytes;
        return d;
    }, "The EGL device the solver uses (RADBAKE_EGL_DEVICE=N picks one).");

    py::class_<Settings>(m, "Settings")
        // Keyword arguments only, each checked by name (make_settings); the defaults are
        // Settings' own (core/settings.h), listed in API.md.
        .def(py::init([](const py::args& args, const py::kwargs& kw) {
                 if (!args.empty()) throw InputError("Settings takes keyword arguments only, e.g. Settings(tile_size=16)");
                 return make_settings(kw);
             }))
        .def_readonly("tile_size", &Settings::tile_size)
        .def_readonly("shoot_level", &Settings::shoot_level)
        .def_readonly("max_page_size", &Settings::max_page_size)
        .def_readonly("max_iterations", &Settings::max_iterations)
        .def_readonly("target_convergence", &Settings::target_convergence)
        .def_readonly("region_check", &Settings::region_check)
        .def_readonly("visibility_resolution", &Settings::visibility_resolution)
        .def_readonly("depth_tolerance", &Settings::depth_tolerance)
        .def_readonly("neighbour_check", &Settings::neighbour_check)
        .def_readonly("ambient", &Settings::ambient)
        .def_readonly("match_normal_maps", &Settings::match_normal_maps)
        .def_readonly("subdivision_levels", &Settings::subdivision_levels)
        .def_readonly("refine_max_tile", &Settings::refine_max_tile)
        .def_readonly("subdivision_reflected", &Settings::subdivision_reflected)
        .def_readonly("disc_weight", &Settings::disc_weight)
        .def_readonly("texels_per_metre", &Settings::texels_per_metre)
        .def_readonly("cluster_cells", &Settings::cluster_cells)
        .def_readonly("cluster_splits", &Settings::cluster_splits)
        .def_readonly("emitter_blocks", &Settings::emitter_blocks)
        .def_readonly("emitter_blocks_cap", &Settings::emitter_blocks_cap)
        .def_readonly("receiver_level", &Settings::receiver_level)
        .def_readonly("receiver_world_size", &Settings::receiver_world_size)
        .def_readonly("coarse_reshots", &Settings::coarse_reshots)
        .def_readonly("shot_cache_mb", &Settings::shot_cache_mb)
        .def_readonly("memory_limit_mb", &Settings::memory_limit_mb)
        .def_readonly("merge_tolerance", &Settings::merge_tolerance)
        .def_readonly("reflected_resolution", &Settings::reflected_resolution)
        .def_property_readonly("reflected_map_resolution", &Settings::reflected_map_resolution)
        .def_property_readonly("receiver_hierarchy", [](const Settings& s) { return switch_value(s.receiver_hierarchy); })
        .def_property_readonly("batched_selection", [](const Settings& s) { return switch_value(s.batched_selection); })
        .def_property_readonly("normalize_shots", [](const Settings& s) { return switch_value(s.normalize_shots); })
        .def_property_readonly("shooter_clusters", [](const Settings& s) { return switch_value(s.shooter_clusters); })
        .def_property_readonly("time_limit_s", [](const Settings& s) -> py::object {
            return s.time_limit_s > 0 ? py::cast(s.time_limit_s) : py::none();
        })
        .def_property_readonly("form_factor", [](const Settings& s) {
            return s.form_factor == FormFactor::Polygon ? "polygon" : "disc";
        })
        .def_property_readonly("units", [](const Settings& s) {
            return s.units == Units::Photometric ? "photometric" : "radiometric";
        });

    py::class_<PageSequence>(m, "PageSequence",
                             "Atlas pages of a Result, each (size, size, 4) float32 RGBA (row 0 = v 0), made "
                             "when indexed; len() pages.")
        .def("__len__", [](const PageSequence& s) { return s.result->pages.size(); })
        .def("__getitem__", [](const PageSequence& s, long i) { return page_array(*s.result, i, s.irradiance); });

    py::class_<Result, std::shared_ptr<Result>>(m, "Result")
        .def_property_readonly("pages", [](const std::shared_ptr<Result>& r) { return PageSequence{r, false}; })
        .def_property_readonly("irradiance_pages", [](const std::shared_ptr<Result>& r) { return PageSequence{r, true}; })
        .def("page", [](const Result& r, long i, bool irr) { return page_array(r, i, irr); }, py::arg("index"),
             py::arg("irradiance") = false, "One page image, (size, size, 4) float32 RGBA, row 0 = v 0.")
        .def_property_readonly("stats", [](const Result& r) { return stats_dict(r.stats); })
        .def("page_of", [](const Result& r, int mesh) {
            const auto& tiles = tiles_of(r, mesh);
            py::array_t<int> a(py::ssize_t(tiles.size()));
            for (size_t i = 0; i < tiles.size(); ++i) a.mutable_data()[i] = tiles[i].page;
            return a;
        }, py::arg("mesh_id"))
        .def("tile_sizes", [](const Result& r, int mesh) {
            const auto& tiles = tiles_of(r, mesh);
            py::array_t<int> a(py::ssize_t(tiles.size()));
            for (size_t i = 0; i < tiles.size(); ++i) a.mutable_data()[i] = tiles[i].page >= 0 ? tiles[i].size : 0;
            return a;
        }, py::arg("mesh_id"), "(T,) tile edge in texels per triangle (0: skipped)")
        .def("page_mesh", [](const Result& r, int page) {
            if (page < 0 || page >= int(r.pages.size()))
                throw py::index_error("page " + std::to_string(page) + " is out of range: the result has " +
                                      std::to_string(r.pages.size()) + " pages");
            return r.pages[size_t(page)].mesh;
        }, py::arg("page"))
        .def("uvs", [](const Result& r, int mesh) {
            const auto& tiles = tiles_of(r, mesh);
            py::array_t<float> a({py::ssize_t(tiles.size()), py::ssize_t(3), py::ssize_t(2)});
            float* p = a.mutable_data();
            for (size_t i = 0; i < tiles.size(); ++i) {
                float s = tiles[i].page >= 0 ? float(r.pages[tiles[i].page].size) : 1.0f;
                for (int c = 0; c < 3; ++c) {
                    p[i * 6 + c * 2] = tiles[i].page >= 0 ? tiles[i].q[c].x / s : 0.0f;
                    p[i * 6 + c * 2 + 1] = tiles[i].page >= 0 ? tiles[i].q[c].y / s : 0.0f;
                }
            }
            return a;
        }, py::arg("mesh_id"), "(T, 3, 2) atlas UVs in [0, 1], v up (Blender's convention)")
        .def("sample", [](const Result& r, int mesh, const py::handle& t, const py::handle& b, bool seamless) {
            return sample(r, mesh, t, b, false, seamless);
        }, py::arg("mesh_id"), py::arg("triangle_ids"), py::arg("barycentrics"), py::arg("seamless") = false,
           "Radiosity at points (triangle, barycentrics) as GL_LINEAR filtering of the pages shows it; "
           "seamless: blended across smooth triangle edges within a texel of them (continuous lightmaps)")
        .def("sample_irradiance", [](const Result& r, int mesh, const py::handle& t, const py::handle& b, bool seamless) {
            return sample(r, mesh, t, b, true, seamless);
        }, py::arg("mesh_id"), py::arg("triangle_ids"), py::arg("barycentrics"), py::arg("seamless") = false)
        .def("save_exr", [](const Result& r, const std::string& prefix) {
            py::gil_scoped_release release;
            return write_result_exr(r, prefix);
        }, py::arg("path_prefix"), "Writes one EXR per page (radiosity RGBA + irradiance); returns the paths.");

    py::class_<gpu::Solver>(m, "Solver")
        .def(py::init([](const Scene& scene, const Settings& settings, bool background_setup) {
            py::gil_scoped_release release;
            return std::make_unique<gpu::Solver>(scene, settings, background_setup);
        }), py::arg("scene"), py::arg("settings") = Settings{}, py::arg("background_setup") = false,
           "Sets the solve up (atlas, elements, GPU buffers) and raises its errors here; with "
           "background_setup=True it returns at once and sets up on its own thread (progress['setting_up']), "
           "whose error wait_setup(), step(), snapshot() and result() raise.")
        .def("wait_setup", &gpu::Solver::wait_setup, py::arg("timeout_s"), py::call_guard<py::gil_scoped_release>(),
             "True once set up (False if timeout_s passed first); raises the setup's error (MemoryError, "
             "GpuError, ValueError) if it failed.")
        .def("step", &gpu::Solver::step, py::arg("n") = 1, py::call_guard<py::gil_scoped_release>())
        .def("start", &gpu::Solver::start, py::call_guard<py::gil_scoped_release>())
        .def("cancel", &gpu::Solver::cancel)
        .def("wait", &wait_interruptibly, py::arg("timeout_s"),
             "True when done; Ctrl-C cancels the solve and raises KeyboardInterrupt.")
        .def_property_readonly("done", [](const gpu::Solver& s) { return s.progress().done; })
        .def_property_readonly("progress", [](const gpu::Solver& s) { return progress_dict(s.progress()); })
        .def("result", &result_interruptibly,
             "Runs to the end if needed (Ctrl-C cancels and raises KeyboardInterrupt) and returns the Result.")
        .def("snapshot", &gpu::Solver::snapshot, py::call_guard<py::gil_scoped_release>(),
             "The current state as a Result without ending the solve (between step() calls).");

    m.def("bake", [](const Scene& scene, const Settings& settings) {
        std::unique_ptr<gpu::Solver> s;
        {
            py::gil_scoped_release release;
            s = std::make_unique<gpu::Solver>(scene, settings);
        }
        auto r = result_interruptibly(*s);  // the engine is freed; the Result is shared, not copied
        for (const auto& w : r->stats.warnings)  // also in stats["warnings"], for Solver users
            if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) < 0) throw py::error_already_set();
        return r;
    }, py::arg("scene"), py::arg("settings") = Settings{},
       "Runs the solver to the end and returns its Result; what the input lost (stats['warnings']) is "
       "also issued as a UserWarning.");

    m.def("render_preview", [](const Scene& scene, const Result& result, const py::handle& eye, const py::handle& target,
                               const py::handle& up, float fov, int width, int height, bool irradiance) {
        gpu::Camera cam;
        cam.eye = as_vec3(eye, "eye");
        cam.target = as_vec3(target, "target");
        cam.up = as_vec3(up, "up");
        cam.vertical_fov_deg = fov;
        cam.width = width;
        cam.height = height;
        if (!(fov > 1.0f && fov < 179.0f)) throw InputError("fov_deg must be in (1, 179)");
        if (glm::length(cam.eye - cam.target) <= 0.0f) throw InputError("eye and target must differ");
        std::vector<float> img;
        {
            py::gil_scoped_release release;
            img = gpu::render_preview(scene, result, cam, irradiance);
        }
        py::array_t<float> a({py::ssize_t(height), py::ssize_t(width), py::ssize_t(4)});
        std::memcpy(a.mutable_data(), img.data(), img.size() * sizeof(float));
        return a;
    }, py::arg("scene"), py::arg("result"), py::arg("eye"), py::arg("target"), py::arg("up") = py::make_tuple(0, 0, 1),
       py::arg("fov_deg") = 50.0f, py::arg("width") = 640, py::arg("height") = 480, py::arg("irradiance") = false,
       "Renders the scene lit by the bake (linear float RGBA, row 0 = bottom, alpha 1 where a baked surface "
       "is seen) from a pinhole camera; irradiance=True shows the irradiance (W/m², the lux view's input) "
       "instead of the radiosity.");

    m.def("save_png", [](const py::handle& image, const std::string& path, const std::string& tonemap, float exposure) {
        auto a = as_float_array(image, "image", {-1, -1, -1});
        long c = long(a.shape(2));
        if (c != 3 && c != 4) throw InputError("image must have 3 or 4 channels");
        if (!(std::isfinite(exposure) && exposure > 0.0f))
            throw InputError("exposure must be a finite number > 0, got " + std::to_string(exposure));
        std::vector<float> rgba(size_t(a.shape(0)) * a.shape(1) * 4, 1.0f);
        for (size_t i = 0; i < size_t(a.shape(0) * a.shape(1)); ++i)
            for (long k = 0; k < c; ++k) rgba[i * 4 + k] = a.data()[i * c + k];
        py::gil_scoped_release release;
        write_preview_png(rgba, int(a.shape(1)), int(a.shape(0)), path, parse_tonemap(tonemap), exposure);
    }, py::arg("image"), py::arg("path"), py::arg("tonemap") = "reinhard", py::arg("exposure") = 1.0f,
       "Tone-maps a linear float image (row 0 = bottom) to an 8-bit sRGB PNG.");
}

}  // namespace rb::py_bind
