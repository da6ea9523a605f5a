// Internal helpers shared by the photometry parsers (not part of the public interface).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "photometry/photometry.h"

namespace rb::photometry_detail {

// ---- text.cpp: bytes → lines → numbers -------------------------------------------------
std::string read_file(const std::string& path);
// Splits on LF, CR LF or a lone CR (EULUMDAT files are DOS text, FORMATS.md 1.1);
// blank lines are kept because EULUMDAT counts lines, never tokens.
std::vector<std::string_view> split_lines(std::string_view text);
std::string_view trim(std::string_view s);
// Whole token as a finite decimal number, locale independent (Blender may set LC_NUMERIC).
// Accepts a leading '+', ".5", and a comma as the decimal mark when there is no '.'.
bool parse_double(std::string_view token, double& out);
// Keeps valid UTF-8, otherwise reads the bytes as ISO-8859-1 (manufacturer headers).
std::string to_utf8(std::string_view bytes);
std::string directory_of(const std::string& path);

// ---- symmetry.cpp: stored C planes → full circle ---------------------------------------
// The C90-C270 mirror comes in two stored halves: EULUMDAT Isym 3 stores C270→C0→C90 (the
// half around C0), LM-63 Type C 90-270 stores the half around C180.
enum class CSymmetry {
    none, rotational, mirror_c0_c180, mirror_c90_c270_front, mirror_c90_c270_back, quadrant
};
// Maps any C (degrees) into the half-open circle [0,360) and then into the stored domain.
double fold_c(CSymmetry s, double c_deg);
double wrap_360(double c_deg);
// Index of the first stored angle outside the domain the symmetry stores, or -1.
int first_outside_domain(CSymmetry s, const std::vector<double>& stored_c);
// Rebuilds the full circle: every image of a stored plane under the symmetry becomes a plane
// of p (c_deg ascending in [0,360)); rows of `stored` are the planes of stored_c, each with
// n_gamma values. Requires first_outside_domain(...) == -1.
void expand_c_planes(CSymmetry s, const std::vector<double>& stored_c,
                     const std::vector<double>& stored, size_t n_gamma, Photometry& p);

// ---- ies_types.cpp: LM-63 Types A and B → C-γ --------------------------------------------
// h_deg/v_deg as in the file, candela row-major by horizontal angle. Resamples onto a C-γ
// grid by rotating direction vectors; see the comment in ies_types.cpp for the frames.
void convert_type_ab(int photometric_type, const std::vector<double>& h_deg,
                     const std::vector<double>& v_deg, const std::vector<double>& candela,
                     Photometry& p);

// ---- photometry.cpp --------------------------------------------------------------------
// Checks the grid, sets max_candela and ldt. `line` locates the intensity table in errors.
void finalize(Photometry& p, int line);

}  // namespace rb::photometry_detail
