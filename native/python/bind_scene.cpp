// radbake_core.Scene: meshes, point/spot/directional lights and luminaires, all validated
// on entry so that nothing bad reaches the GPU.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <pybind11/stl.h>

#include "core/errors.h"
#include "core/limits.h"
#include "core/scene.h"
#include "photometry/photometry.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace rb::py_bind {
namespace {

std::string number(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    return buf;
}

void check_range(const std::vector<glm::vec3>& v, const char* name, float lo, float hi, bool hi_open) {
    for (size_t i = 0; i < v.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            float x = v[i][c];
            if (x < lo || (hi_open ? x >= hi : x > hi))
                throw InputError(std::string(name) + "[" + std::to_string(i) + "] = " + number(x) + " is outside [" +
                                 number(lo) + ", " + (std::isinf(hi) ? std::string("inf") : number(hi)) +
                                 (hi_open ? ")" : "]") +
                                 (std::isinf(hi) || hi_open ? "" : " (limit: the solve runs in float32)"));
        }
}

std::vector<glm::vec3> read_image(const py::handle& obj, const char* name, int& w, int& h) {
    py::array raw = py::array::ensure(obj);
    if (!raw || raw.ndim() != 3 || (raw.shape(2) != 3 && raw.shape(2) != 4))
        throw InputError(std::string(name) + " must have shape (H, W, 3) or (H, W, 4)");
    auto a = as_float_array(raw, name, {-1, -1, long(raw.shape(2))});
    h = int(a.shape(0)), w = int(a.shape(1));
    if (w < 1 || h < 1) throw InputError(std::string(name) + " must not be empty");
    std::vector<glm::vec3> img(size_t(w) * h);
    const float* p = a.data();
    const long c = long(a.shape(2));
    for (size_t i = 0; i < img.size(); ++i) img[i] = {p[i * c], p[i * c + 1], p[i * c + 2]};
    return img;
}

void read_corner_normals(Mesh& m, const py::handle& normals, size_t nv, size_t nt) {
    py::array raw = py::array::ensure(normals);
    if (raw && raw.ndim() == 2) {
        auto per_vertex = as_vecs<glm::vec3>(as_float_array(raw, "normals", {long(nv), 3}));
        for (const auto& t : m.triangles)
            for (int c = 0; c < 3; ++c) m.corner_normals.push_back(per_vertex[t[c]]);
    } else {
        m.corner_normals = as_vecs<glm::vec3>(as_float_array(normals, "normals", {long(nt), 3, 3}));
    }
}

int add_mesh(Scene& s, const py::handle& positions, const py::handle& triangles, const py::handle& reflectance,
             const py::handle& emission, const py::handle& normals, const std::string& name,
             const py::handle& texcoords, const py::handle& albedo_texture, const py::handle& tangents,
             const py::handle& normal_map, float normal_map_strength, int tile_size, bool calculation_surface,
             double texels_per_metre, const py::handle& spot_axis, float spot_size, float spot_blend,
             bool spot_cosine_falloff, float spread) {
    Mesh m;
    if (!(spread > 0.0f && spread <= 3.14159266f)) throw InputError("spread must be in (0, pi], got " + std::to_string(spread));
    m.spread = std::min(spread, 3.14159265f);
    if (!spot_axis.is_none()) {
        const glm::vec3 axis = as_vec3(spot_axis, "spot_axis");
        if (!(glm::length(axis) > 0.0f) || !std::isfinite(glm::length(axis)))
            throw InputError("spot_axis must be a non-zero finite vector");
        if (!(spot_size > 0.0f && spot_size <= 3.14159266f) || !(spot_blend >= 0.0f && spot_blend <= 1.0f))
            throw InputError("spot_size must be in (0, pi] and spot_blend in [0, 1]");
        m.spot_masked = true;
        m.spot_cone = {glm::normalize(axis), spot_size, spot_blend, spot_cosine_falloff};
    }
    if (!(std::isfinite(texels_per_metre) && texels_per_metre >= 0.0 && texels_per_metre <= 1e6))
        throw InputError("texels_per_metre must be 0 (the Settings') or a texel density in (0, 1e6] per metre, got " +
                         std::to_string(texels_per_metre));
    m.texels_per_metre = texels_per_metre;
    m.name = name;
    m.calculation_surface = calculation_surface;
    if (tile_size != 0 && (tile_size < 4 || tile_size > 4096 || (tile_size & (tile_size - 1))))
        throw InputError("tile_size must be 0 (the Settings' tile) or a power of two in [4, 4096], got " +
                         std::to_string(tile_size));
    m.tile_size = tile_size;
    m.positions = as_vecs<glm::vec3>(as_float_array(positions, "positions", {-1, 3}));
    auto idx = as_index_array(triangles, "triangles", 3);
    const size_t nv = m.positions.size(), nt = idx.size() / 3;
    for (size_t i = 0; i < idx.size(); ++i)
        if (idx[i] < 0 || size_t(idx[i]) >= nv)
            throw InputError("triangles[" + std::to_string(i / 3) + "] refers to vertex " + std::to_string(idx[i]) +
                             ", outside [0, " + std::to_string(nv) + ")");
    for (size_t t = 0; t < nt; ++t) m.triangles.emplace_back(idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]);
    m.reflectance = per_row_rgb(reflectance, "reflectance", nt);
    check_range(m.reflectance, "reflectance", 0.0f, 1.0f, true);
    m.emission = emission.is_none() ? std::vector<glm::vec3>(nt, glm::vec3(0.0f)) : per_row_rgb(emission, "emission", nt);
    check_range(m.emission, "emission", 0.0f, float(k_max_light), false);
    if (calculation_surface) {
        for (const glm::vec3& e : m.emission)
            if (e != glm::vec3(0.0f)) throw InputError("a calculation surface cannot emit: pass emission=None");
        std::fill(m.reflectance.begin(), m.reflectance.end(), glm::vec3(0.0f));  // it does not bounce
    }
    // The masks shape every shot of the mesh's triangles, its reflected light's too: they are
    // for lamp meshes, which reflect nothing.
    if (m.spot_masked || m.spread_masked())
        for (const glm::vec3& r : m.reflectance)
            if (r != glm::vec3(0.0f))
                throw InputError("spot_axis and spread shape a lamp's emission: the mesh must reflect nothing "
                                 "(reflectance=0)");
    if (!normals.is_none()) read_corner_normals(m, normals, nv, nt);
    if (!texcoords.is_none()) m.corner_texcoords = as_vecs<glm::vec2>(as_float_array(texcoords, "texcoords", {long(nt), 3, 2}));
    if (!albedo_texture.is_none()) {
        if (texcoords.is_none()) throw InputError("albedo_texture needs texcoords");
        m.albedo = read_image(albedo_texture, "albedo_texture", m.albedo_width, m.albedo_height);
        check_range(m.albedo, "albedo_texture", 0.0f, INFINITY, false);
    }
    if (!normal_map.is_none()) {
        if (texcoords.is_none() || tangents.is_none()) throw InputError("normal_map needs texcoords and tangents");
        m.corner_tangents = as_vecs<glm::vec4>(as_float_array(tangents, "tangents", {long(nt), 3, 4}));
        m.normal_map = read_image(normal_map, "normal_map", m.normal_map_width, m.normal_map_height);
        if (!std::isfinite(normal_map_strength) || normal_map_strength < 0.0f)
            throw InputError("normal_map_strength must be finite and >= 0");
        m.normal_map_strength = normal_map_strength;
    }
    s.meshes.push_back(std::move(m));
    return int(s.meshes.size()) - 1;
}

glm::vec3 non_negative(const py::handle& v, const char* name) {
    glm::vec3 x = as_vec3(v, name);
    if (x.x < 0 || x.y < 0 || x.z < 0) throw InputError(std::string(name) + " must be >= 0");
    return x;
}

// A light's intensity or irradiance: >= 0 and at most k_max_light (core/limits.h).
glm::vec3 light_value(const py::handle& v, const char* name) {
    glm::vec3 x = non_negative(v, name);
    const float peak = std::max(x.x, std::max(x.y, x.z));
    if (double(peak) > k_max_light)
        throw InputError(std::string(name) + " = " + number(peak) + " is above " + number(k_max_light) +
                         " (limit: the solve runs in float32)");
    return x;
}

glm::mat3 orientation_of(const py::handle& obj) {
    if (obj.is_none()) return Luminaire{}.orientation;
    auto a = as_float_array(obj, "orientation", {3, 3});
    const float* p = a.data();
    // Columns of the given 3x3 matrix are n0, r0, u0.
    glm::mat3 m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[c][r] = p[r * 3 + c];
    for (int c = 0; c < 3; ++c)
        if (std::fabs(glm::length(m[c]) - 1.0f) > 1e-3f) throw InputError("orientation columns must be unit vectors");
    // Orthonormal, of either handedness: the other one mirrors the distribution, as
    // mirroring the luminaire does (C is measured from C0 towards C90). A skew of a few
    // degrees passed the old determinant test (|det| >= 0.99: up to ~8 deg).
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            if (std::fabs(glm::dot(m[a], m[b])) > 1e-3f)
                throw InputError("orientation columns (nadir, C0, C90) must be perpendicular: columns " +
                                 std::to_string(a) + " and " + std::to_string(b) + " meet at " +
                                 std::to_string(glm::degrees(std::acos(std::clamp(glm::dot(m[a], m[b]), -1.0f, 1.0f)))) +
                                 " degrees");
    return m;
}

}  // namespace

void bind_scene(py::module_& m) {
    py::class_<Scene>(m, "Scene", "Triangle meshes and lights to bake (SI units, Blender's world space).")
        .def(py::init<>())
        .def("add_mesh", &add_mesh, py::arg("positions"), py::arg("triangles"),
             py::arg("reflectance") = py::make_tuple(0.5, 0.5, 0.5), py::arg("emission") = py::none(),
             py::arg("normals") = py::none(), py::arg("name") = "", py::arg("texcoords") = py::none(),
             py::arg("albedo_texture") = py::none(), py::arg("tangents") = py::none(),
             py::arg("normal_map") = py::none(), py::arg("normal_map_strength") = 1.0f,
             py::arg("tile_size") = 0, py::arg("calculation_surface") = false, py::arg("texels_per_metre") = 0.0,
             py::arg("spot_axis") = py::none(), py::arg("spot_size") = 0.785398f, py::arg("spot_blend") = 0.15f,
             py::arg("spot_cosine_falloff") = true, py::arg("spread") = 3.14159265f,
             "Adds a mesh; returns its id. Emission is Lambertian exitance (W/m²) from the front side. "
             "tile_size: this mesh's tile edge (0 = the Settings'). texels_per_metre: this mesh's texel "
             "density (0 = the Settings'; tile_size wins when both are set). spot_axis (with spot_size, "
             "spot_blend, spot_cosine_falloff as add_spot_light's): the emission toward each receiver is "
             "masked by Blender's spot cone of the direction from the emitting point, a spot lamp with a "
             "radius (a sphere of this mesh). spread: an area lamp's Spread, full angle in radians (pi: "
             "Lambertian), Cycles' soft-box profile keeping the power. calculation_surface: it receives "
             "light (read its irradiance) but casts no shadow and does not bounce (reflectance "
             "ignored), e.g. a work plane; it cannot emit")
        .def("add_point_light", [](Scene& s, const py::handle& pos, const py::handle& intensity, const std::string& name) {
            s.point_lights.push_back({name, as_vec3(pos, "position"), light_value(intensity, "intensity")});
            return int(s.point_lights.size()) - 1;
        }, py::arg("position"), py::arg("intensity"), py::arg("name") = "")
        .def("add_spot_light", [](Scene& s, const py::handle& pos, const py::handle& dir, const py::handle& intensity,
                                  float size, float blend, const std::string& name, bool cosine) {
            if (!(size > 0.0f && size <= 3.14159266f)) throw InputError("spot_size must be in (0, pi]");
            if (!(blend >= 0.0f && blend <= 1.0f)) throw InputError("spot_blend must be in [0, 1]");
            glm::vec3 d = as_vec3(dir, "direction");
            if (!(glm::length(d) > 0.0f)) throw InputError("direction must be non-zero");
            s.spot_lights.push_back({name, as_vec3(pos, "position"), glm::normalize(d), light_value(intensity, "intensity"), size, blend, cosine});
            return int(s.spot_lights.size()) - 1;
        }, py::arg("position"), py::arg("direction"), py::arg("intensity"), py::arg("spot_size"),
           py::arg("spot_blend") = 0.15f, py::arg("name") = "", py::arg("cosine_falloff") = true,
           "Blender spot; cosine_falloff: Cycles <= 3.6 also scales by cos(angle to axis).")
        .def("set_sky", [](Scene& s, const py::handle& radiance, int directions) {
                 const auto v = per_row_rgb(radiance, "radiance", 1);
                 check_range(v, "radiance", 0.0f, float(k_max_light), false);
                 if (directions < 8 || directions > 4096)
                     throw InputError("directions must be in [8, 4096], got " + std::to_string(directions));
                 s.sky.radiance = v[0];
                 s.sky.directions = directions;
             }, py::arg("radiance"), py::arg("directions") = 128,
             "Uniform sky of this radiance (W/m²/sr, (3,) or a number; 0 = none), shot from "
             "`directions` parallel lights of equal solid angle.")
        .def("add_directional_light", [](Scene& s, const py::handle& dir, const py::handle& irr, const std::string& name) {
            glm::vec3 d = as_vec3(dir, "direction");
            if (!(glm::length(d) > 0.0f)) throw InputError("direction must be non-zero");
            s.directional_lights.push_back({name, glm::normalize(d), light_value(irr, "irradiance")});
            return int(s.directional_lights.size()) - 1;
        }, py::arg("direction"), py::arg("irradiance"), py::arg("name") = "")
        .def("add_luminaire", [](Scene& s, const py::handle& pos, std::shared_ptr<Photometry> phot,
                                 const py::handle& orientation, float scale, const py::handle& color, const std::string& name) {
            if (!phot) throw InputError("photometry must be a radbake_core.Photometry");
            if (!(scale >= 0.0f) || !std::isfinite(scale)) throw InputError("scale must be finite and >= 0");
            Luminaire l;
            l.name = name;
            l.position = as_vec3(pos, "position");
            l.orientation = orientation_of(orientation);
            l.photometry = phot;
            l.scale = scale;
            l.color = non_negative(color, "color");
            const double peak = phot->ldt.imax * double(scale) * std::max(l.color.x, std::max(l.color.y, l.color.z));
            if (peak > k_max_light)
                throw InputError("the luminaire's peak intensity " + number(peak) + " cd (file x scale x color) is above " +
                                 number(k_max_light) + " (limit: the solve runs in float32)");
            s.luminaires.push_back(l);
            return int(s.luminaires.size()) - 1;
        }, py::arg("position"), py::arg("photometry"), py::arg("orientation") = py::none(), py::arg("scale") = 1.0f,
           py::arg("color") = py::make_tuple(1.0, 1.0, 1.0), py::arg("name") = "")
        .def_property_readonly("mesh_count", [](const Scene& s) { return s.meshes.size(); })
        .def_property_readonly("triangle_count", &Scene::triangle_count)
        .def_property_readonly("light_count", [](const Scene& s) {
            return s.point_lights.size() + s.spot_lights.size() + s.directional_lights.size() + s.luminaires.size();
        });
}

}  // namespace rb::py_bind
