#include "reference/reference_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"
#include "reference/parallel.h"
#include "reference/refine.h"

namespace rb::reference {

namespace {

// Dense-ish O(n²) storage and work: beyond this the reference stops being "small scenes only".
constexpr size_t kMaxElements = 40000;

double max_component(const glm::dvec3& v) { return std::max({v.x, v.y, v.z}); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ReferenceSettings validated(ReferenceSettings s) {
    if (s.subdivisions < 1 || s.subdivisions > 256)
        throw InputError("subdivisions must be in [1, 256], got " + std::to_string(s.subdivisions));
    if (s.source_samples < 1 || s.source_samples > 4096)
        throw InputError("source_samples must be in [1, 4096], got " +
                         std::to_string(s.source_samples));
    if (!(std::isfinite(s.tolerance) && s.tolerance > 0.0))
        throw InputError("tolerance must be finite and > 0");
    if (s.max_sweeps < 1) throw InputError("max_sweeps must be >= 1");
    return s;
}

}  // namespace

ReferenceSolver::ReferenceSolver(const Scene& scene, ReferenceSettings settings)
    : m_scene(scene, settings.photometric), m_settings(validated(settings)) {
    m_cells = std::max(1, int(std::lround(std::sqrt(double(m_settings.source_samples)))));
    build_elements();
}

void ReferenceSolver::build_elements() {
    const auto& tris = m_scene.triangles();
    const int n = m_settings.subdivisions;
    size_t live = 0;
    for (const RefTriangle& t : tris) live += t.area > 0.0;
    if (live * size_t(n) * size_t(n) > kMaxElements)
        throw InputError("subdivisions: " + std::to_string(live) + " triangles x " +
                         std::to_string(n * n) + " elements exceed the reference solver's " +
                         std::to_string(kMaxElements) + " (small scenes only)");
    m_first_element.assign(tris.size(), -1);
    for (int t = 0; t < int(tris.size()); ++t) {
        const RefTriangle& tri = tris[t];
        if (tri.area <= 0.0) {
            ++m_stats.skipped_triangles;
            continue;
        }
        m_first_element[t] = int(m_elements.size());
        refine_triangle(glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(0, 1), n,
                        [&](int, const glm::dvec2& b0, const glm::dvec2& b1, const glm::dvec2& b2) {
            Element e;
            e.triangle = t;
            e.bary[0] = b0;
            e.bary[1] = b1;
            e.bary[2] = b2;
            // The parent's normal and exact area share: sub-triangles are congruent.
            e.source = SourceTriangle{m_scene.position(t, b0), m_scene.position(t, b1),
                                      m_scene.position(t, b2), tri.normal,
                                      tri.area / double(n * n), t};
            const glm::dvec2 bc = (b0 + b1 + b2) / 3.0;
            e.receiver = Receiver{m_scene.position(t, bc), m_scene.shading_normal(t, bc), t};
            e.reflectance = m_scene.reflectance(t, bc);
            e.emission = tri.emission;
            m_elements.push_back(e);
        });
    }
    m_stats.triangles = int(tris.size());
    m_stats.elements = int(m_elements.size());
}

void ReferenceSolver::build_form_factors() {
    const int count = int(m_elements.size());
    std::vector<std::vector<Entry>> rows(count);
    m_direct.assign(count, glm::dvec3(0.0));
    const Bvh& bvh = m_scene.bvh();
    parallel_for(count, [&](int i) {
        const Element& ei = m_elements[i];
        for (int j = 0; j < count; ++j) {
            // Same triangle: coplanar, F = 0 (cosθ_j = 0 everywhere).
            if (m_elements[j].triangle == ei.triangle) continue;
            const double f = element_form_factor(ei.receiver, m_elements[j].source, m_cells, bvh);
            if (f > 0.0) rows[i].push_back({j, f});
        }
        m_direct[i] = element_direct(i);
    }, 4);
    m_row.assign(count + 1, 0);
    for (int i = 0; i < count; ++i) m_row[i + 1] = m_row[i] + rows[i].size();
    m_entries.clear();
    m_entries.reserve(m_row[count]);
    for (auto& r : rows) m_entries.insert(m_entries.end(), r.begin(), r.end());
    m_stats.form_factors = m_entries.size();
}

// Element mean of the direct irradiance over m×m cells: a point light near a surface varies
// as 1/r² across an element, and the centroid value alone would not conserve its flux.
glm::dvec3 ReferenceSolver::element_direct(int i) const {
    const Element& e = m_elements[i];
    glm::dvec3 sum(0.0);
    refine_triangle(e.bary[0], e.bary[1], e.bary[2], m_cells,
                    [&](int, const glm::dvec2& b0, const glm::dvec2& b1, const glm::dvec2& b2) {
        const glm::dvec2 bc = (b0 + b1 + b2) / 3.0;
        sum += m_scene.direct_irradiance(m_scene.position(e.triangle, bc),
                                         m_scene.shading_normal(e.triangle, bc), e.triangle);
    });
    return sum / double(m_cells * m_cells);
}

// Gauss–Seidel in place. For a non-negative iteration matrix with ‖ρF‖∞ ≤ q < 1 the error
// after a sweep is bounded by q/(1-q) times the sweep's change (Banach): stop on that bound,
// not on the change itself, which understates the error by 1/(1-ρ) in bright closed rooms.
void ReferenceSolver::gauss_seidel() {
    const int count = int(m_elements.size());
    double q = 0.0;
    for (int i = 0; i < count; ++i) {
        double row_sum = 0.0;
        for (size_t k = m_row[i]; k < m_row[i + 1]; ++k) row_sum += m_entries[k].f;
        q = std::max(q, max_component(m_elements[i].reflectance) * row_sum);
    }
    const double factor = q < 1.0 ? q / (1.0 - q) : std::numeric_limits<double>::infinity();
    m_radiosity.assign(count, glm::dvec3(0.0));
    for (int i = 0; i < count; ++i)
        m_radiosity[i] = m_elements[i].emission + m_elements[i].reflectance * m_direct[i];
    m_stats.converged = false;
    for (m_stats.sweeps = 1; m_stats.sweeps <= m_settings.max_sweeps; ++m_stats.sweeps) {
        double change = 0.0, largest = 0.0;
        for (int i = 0; i < count; ++i) {
            glm::dvec3 h = m_direct[i];
            for (size_t k = m_row[i]; k < m_row[i + 1]; ++k)
                h += m_entries[k].f * m_radiosity[m_entries[k].j];
            const glm::dvec3 b = m_elements[i].emission + m_elements[i].reflectance * h;
            change = std::max(change, max_component(glm::abs(b - m_radiosity[i])));
            largest = std::max(largest, max_component(b));
            m_radiosity[i] = b;
        }
        m_stats.error_bound = largest > 0.0 ? factor * change / largest : 0.0;
        if (m_stats.error_bound < m_settings.tolerance) {
            m_stats.converged = true;
            break;
        }
    }
    m_stats.sweeps = std::min(m_stats.sweeps, m_settings.max_sweeps);
}

void ReferenceSolver::finish_stats() {
    const int count = int(m_elements.size());
    m_irradiance.assign(count, glm::dvec3(0.0));
    double residual = 0.0, largest = 0.0;
    glm::dvec3 emitted = m_scene.light_power(), absorbed(0.0);
    for (int i = 0; i < count; ++i) {
        const Element& e = m_elements[i];
        glm::dvec3 h = m_direct[i];
        for (size_t k = m_row[i]; k < m_row[i + 1]; ++k)
            h += m_entries[k].f * m_radiosity[m_entries[k].j];
        m_irradiance[i] = h;
        residual = std::max(residual,
                            max_component(glm::abs(e.emission + e.reflectance * h - m_radiosity[i])));
        largest = std::max(largest, max_component(m_radiosity[i]));
        emitted += e.source.area * e.emission;
        absorbed += e.source.area * (1.0 - e.reflectance) * h;
    }
    m_stats.residual = largest > 0.0 ? residual / largest : 0.0;
    m_stats.emitted_power = emitted;
    m_stats.absorbed_power = absorbed;
}

void ReferenceSolver::solve() {
    if (m_solved) return;
    const auto t0 = std::chrono::steady_clock::now();
    build_form_factors();
    m_stats.seconds_form_factors = seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    gauss_seidel();
    finish_stats();
    m_stats.seconds_solve = seconds_since(t1);
    m_stats.seconds = seconds_since(t0);
    m_solved = true;
}

void ReferenceSolver::require_solved(const char* what) const {
    if (!m_solved) throw std::logic_error(std::string(what) + ": call solve() first");
}

glm::dvec3 ReferenceSolver::gather(const Receiver& r) const {
    glm::dvec3 h = m_scene.direct_irradiance(r.x, r.n, r.triangle);
    const Bvh& bvh = m_scene.bvh();
    for (size_t j = 0; j < m_elements.size(); ++j) {
        const Element& e = m_elements[j];
        if (e.triangle == r.triangle || max_component(m_radiosity[j]) <= 0.0) continue;
        h += m_radiosity[j] * element_form_factor(r, e.source, m_cells, bvh);
    }
    return h;
}

void ReferenceSolver::gather_points(int mesh, const std::vector<int>& triangles,
                                    const std::vector<glm::dvec2>& bary,
                                    std::vector<glm::dvec3>* radiosity,
                                    std::vector<glm::dvec3>* irradiance) const {
    require_solved("ReferenceSolver query");
    if (triangles.size() != bary.size())
        throw InputError("barycentrics: " + std::to_string(bary.size()) + " rows for " +
                         std::to_string(triangles.size()) + " triangle_ids");
    std::vector<int> global(triangles.size());
    for (size_t k = 0; k < triangles.size(); ++k) {
        global[k] = m_scene.global_index(mesh, triangles[k]);
        if (!std::isfinite(bary[k].x) || !std::isfinite(bary[k].y))
            throw InputError("barycentrics: row " + std::to_string(k) + " is not finite");
    }
    const int count = int(triangles.size());
    if (radiosity) radiosity->assign(count, glm::dvec3(0.0));
    if (irradiance) irradiance->assign(count, glm::dvec3(0.0));
    parallel_for(count, [&](int k) {
        const int t = global[k];
        const RefTriangle& tri = m_scene.triangles()[t];
        if (tri.area <= 0.0) return;  // skipped triangle: radiosity 0, never NaN
        const Receiver r{m_scene.position(t, bary[k]), m_scene.shading_normal(t, bary[k]), t};
        const glm::dvec3 h = gather(r);
        if (irradiance) (*irradiance)[k] = h;
        if (radiosity) (*radiosity)[k] = tri.emission + m_scene.reflectance(t, bary[k]) * h;
    }, 1);
}

std::vector<glm::dvec3> ReferenceSolver::radiosity(int mesh, const std::vector<int>& triangles,
                                                   const std::vector<glm::dvec2>& bary) const {
    std::vector<glm::dvec3> out;
    gather_points(mesh, triangles, bary, &out, nullptr);
    return out;
}

std::vector<glm::dvec3> ReferenceSolver::irradiance(int mesh, const std::vector<int>& triangles,
                                                    const std::vector<glm::dvec2>& bary) const {
    std::vector<glm::dvec3> out;
    gather_points(mesh, triangles, bary, nullptr, &out);
    return out;
}

double ReferenceSolver::triangle_form_factor(int mesh_a, int tri_a, int mesh_b, int tri_b) const {
    require_solved("triangle_form_factor");
    const int a = m_scene.global_index(mesh_a, tri_a), b = m_scene.global_index(mesh_b, tri_b);
    if (m_first_element[a] < 0 || m_first_element[b] < 0) return 0.0;
    const int per = m_settings.subdivisions * m_settings.subdivisions;
    const int b0 = m_first_element[b], b1 = b0 + per;
    double sum = 0.0;
    for (int i = m_first_element[a]; i < m_first_element[a] + per; ++i)
        for (size_t k = m_row[i]; k < m_row[i + 1]; ++k)
            if (m_entries[k].j >= b0 && m_entries[k].j < b1) sum += m_entries[k].f;
    return sum / double(per);  // equal element areas: the area average is the mean
}

}  // namespace rb::reference
