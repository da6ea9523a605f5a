// One normalised photometric description, whatever file it came from (EULUMDAT or IES).
// CIE C-γ system: γ = 0 at nadir, 180 at zenith; C counter-clockwise seen from above,
// C0 along the luminaire's r0 axis. Intensities in candela (already multiplied by every
// conversion factor and multiplier the file declares).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rb {

// Light distribution texture (paper 3.2): uniform grid, one row per C-plane, normalised by
// Imax. Texel (i, j) holds I(C = j·360/height, γ = i·gamma_max/(width-1)) / Imax. Sampled with
// GL_LINEAR, repeat along C (rows) and clamp along γ, with the texture coordinates
//   u = (0.5 + γ/gamma_max·(width-1)) / width,   v = (0.5 + C/360·height) / height,
// so that texel centres sit exactly on the grid angles. gamma_max is 90 when no flux leaves
// the upper half space (the paper's n'g × mc half-space texture) and 180 otherwise.
struct LightDistributionTexture {
    int width = 0;    // γ samples
    int height = 0;   // C samples (C = 360 is C = 0 again through the repeat wrap)
    double gamma_max = 90.0;
    double imax = 0.0;          // cd, the normalisation
    std::vector<float> values;  // width*height, row-major (row = C plane), in [0,1]
};

struct Photometry {
    std::string source;         // file path (or "<memory>")
    std::string format;         // "EULUMDAT" or "IES LM-63-xxxx"
    std::vector<double> c_deg;  // full circle, ascending, in [0,360)
    std::vector<double> gamma_deg;  // ascending, within [0,180]
    std::vector<double> candela;    // c_deg.size() * gamma_deg.size(), row = C plane
    double max_candela = 0.0;
    double declared_lumens = -1.0;  // < 0 when the file gives absolute photometry only
    LightDistributionTexture ldt;   // built by the parser, see make_ldt
    // Added by the photometry owner (no existing member changed):
    double light_output_ratio = -1.0;  // LORL/100 from EULUMDAT line 23; < 0 when unknown (IES)
    std::vector<std::pair<std::string, std::string>> keywords;  // IES [KEYWORD] text, UTF-8
    std::vector<std::string> warnings;  // tolerated oddities (ignored trailer, Dc mismatch...)

    // Bilinear lookup of the LDT exactly as the GPU samples it (candela).
    double intensity(double c_deg, double gamma_deg) const;
    // ∫ I dΩ over the sphere from the LDT lookup (lm).
    double integrated_lumens() const;
    // Piecewise-linear lookup on the parsed grid itself (cd): linear in γ between listed
    // angles (0 outside the listed γ range), linear in C with wrap across 360°.
    double raw_intensity(double c_deg, double gamma_deg) const;
};

// Resamples the raw grid onto the texture grid (piecewise-linear in C and γ, raw_intensity).
// gamma_samples / c_samples <= 0 (the default) choose the coarsest uniform grid that contains
// every angle of the file (so the texture reproduces raw_intensity exactly), capped at
// 721 γ samples and 1440 C-planes for irregular grids. Full sphere: see ldt.cpp.
LightDistributionTexture make_ldt(const Photometry& p, int gamma_samples = 0,
                                  int c_samples = 0);

// Parsers throw PhotometryError (native/core/errors.h) naming file, line and expectation.
Photometry load_eulumdat(const std::string& path);
Photometry parse_eulumdat(const std::string& text, const std::string& name);
Photometry load_ies(const std::string& path);
Photometry parse_ies(const std::string& text, const std::string& name,
                     const std::string& directory);  // directory for TILT=<file>
// Dispatches on the extension (.ldt / .ies, case-insensitive) or on the content.
Photometry load_photometry(const std::string& path);

// Files larger than this are refused (PhotometryError) before they are read: real EULUMDAT
// and IES files are kilobytes to hundreds of kilobytes.
constexpr size_t k_max_photometry_bytes = size_t(16) << 20;

}  // namespace rb
