// CPU double-precision reference radiosity solver: the ground truth the GPU solver is judged
// against (issue 6). Each triangle is refined into N×N constant elements; the point-collocation
// system B_i = E_i + ρ_i (Σ_j F_ij B_j + D_i) is solved to full convergence by Gauss–Seidel,
// with F_ij the form factor from element i's centroid to element j (quadrature with one
// visibility ray per cell, exact near field, see form_factor.h) and D_i the direct irradiance
// of point lights and luminaires. Queries are final gathers at exact points, not element
// look-ups, so they are as sharp as the quadrature wherever the GPU samples a texel.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "reference/form_factor.h"
#include "reference/reference_scene.h"

namespace rb::reference {

struct ReferenceSettings {
    int subdivisions = 8;     // N: each triangle becomes N² elements
    int source_samples = 16;  // quadrature cells per source element, rounded to a square m²
    double tolerance = 1e-10; // bound on the relative max-norm error of B at the stop
    int max_sweeps = 10000;
    bool photometric = false; // luminaires in cd (lm/m² output) instead of W/sr (/683)
};

struct ReferenceStats {
    glm::dvec3 emitted_power{0.0};   // W: Σ A E + light flux
    glm::dvec3 absorbed_power{0.0};  // W: Σ A (1-ρ) H
    int sweeps = 0;
    double residual = 0.0;           // max_i |B - E - ρ(FB + D)| / max_i |B| after the solve
    double error_bound = 0.0;        // contraction bound on the max-norm relative error
    bool converged = false;
    int elements = 0;
    int triangles = 0;
    int skipped_triangles = 0;       // zero-area
    size_t form_factors = 0;         // stored non-zero F_ij
    double seconds_form_factors = 0.0, seconds_solve = 0.0, seconds = 0.0;
};

class ReferenceSolver {
public:
    // Copies and validates the scene (rb::InputError naming the field).
    ReferenceSolver(const Scene& scene, ReferenceSettings settings);

    void solve();  // form factors + Gauss–Seidel; idempotent

    // Final gather at points of one mesh: radiosity E + ρ(x)·H(x) (W/m²) and irradiance
    // H(x) = Σ_j B_j F(x → j) + direct (W/m²). bary = (u, v), x = (1-u-v)p0 + u p1 + v p2.
    std::vector<glm::dvec3> radiosity(int mesh, const std::vector<int>& triangles,
                                      const std::vector<glm::dvec2>& bary) const;
    std::vector<glm::dvec3> irradiance(int mesh, const std::vector<int>& triangles,
                                       const std::vector<glm::dvec2>& bary) const;

    // Area-averaged triangle-to-triangle form factor from the element matrix (with
    // visibility): F_ab = 1/A_a Σ_{i∈a} A_i Σ_{j∈b} F_ij. For reciprocity checks.
    double triangle_form_factor(int mesh_a, int tri_a, int mesh_b, int tri_b) const;

    // Per-element solution (element order: triangle by triangle, refine_triangle order).
    const std::vector<glm::dvec3>& element_radiosity() const { return m_radiosity; }
    const std::vector<glm::dvec3>& element_irradiance() const { return m_irradiance; }

    ReferenceStats stats() const { return m_stats; }
    const ReferenceSettings& settings() const { return m_settings; }

private:
    struct Element {
        int triangle = 0;
        glm::dvec2 bary[3];     // corners in the parent triangle's barycentrics
        SourceTriangle source;  // geometry as a source
        Receiver receiver;      // centroid with the shading normal there
        glm::dvec3 reflectance{0.0}, emission{0.0};
    };
    struct Entry {
        int j;
        double f;
    };

    void build_elements();
    void build_form_factors();
    glm::dvec3 element_direct(int i) const;
    void gauss_seidel();
    void finish_stats();
    glm::dvec3 gather(const Receiver& r) const;
    void gather_points(int mesh, const std::vector<int>& triangles,
                       const std::vector<glm::dvec2>& bary, std::vector<glm::dvec3>* radiosity,
                       std::vector<glm::dvec3>* irradiance) const;
    void require_solved(const char* what) const;

    ReferenceScene m_scene;
    ReferenceSettings m_settings;
    int m_cells = 4;  // m: quadrature cells per side of a source element
    std::vector<Element> m_elements;
    std::vector<int> m_first_element;  // per global triangle, -1 when skipped
    std::vector<size_t> m_row;         // CSR rows of F
    std::vector<Entry> m_entries;
    std::vector<glm::dvec3> m_direct, m_radiosity, m_irradiance;
    ReferenceStats m_stats;
    bool m_solved = false;
};

}  // namespace rb::reference
