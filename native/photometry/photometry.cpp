// Format dispatch and the checks every parser's result passes before it is returned, so a
// caller never sees a half-filled Photometry.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/errors.h"
#include "photometry/detail.h"

namespace rb {
namespace photometry_detail {

void finalize(Photometry& p, int line) {
    const size_t nc = p.c_deg.size(), ng = p.gamma_deg.size();
    if (nc == 0 || ng == 0 || p.candela.size() != nc * ng)
        throw PhotometryError(p.source, line, "expected a non-empty C × gamma intensity table");
    for (size_t j = 0; j < nc; ++j)
        if (p.c_deg[j] < 0.0 || p.c_deg[j] >= 360.0 || (j > 0 && !(p.c_deg[j] > p.c_deg[j - 1])))
            throw PhotometryError(p.source, line, "expected C planes ascending in [0,360)");
    for (size_t i = 0; i < ng; ++i)
        if (p.gamma_deg[i] < 0.0 || p.gamma_deg[i] > 180.0 ||
            (i > 0 && !(p.gamma_deg[i] > p.gamma_deg[i - 1])))
            throw PhotometryError(p.source, line, "expected gamma ascending in [0,180]");
    p.max_candela = 0.0;
    for (const double v : p.candela) {
        if (!std::isfinite(v) || v < 0.0)
            throw PhotometryError(p.source, line, "expected finite non-negative intensities");
        p.max_candela = std::max(p.max_candela, v);
    }
    if (!(p.max_candela > 0.0))
        throw PhotometryError(p.source, line, "expected at least one positive intensity");
    p.ldt = make_ldt(p);
}

}  // namespace photometry_detail

namespace {

std::string lower_extension(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of("/\\");
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

// Without a telling extension: IES files mention TILT= before their data (LM-63 §2.1);
// EULUMDAT has no such marker.
bool looks_like_ies(const std::string& text) {
    std::string head = text.substr(0, std::min<size_t>(text.size(), 65536));
    for (char& ch : head) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return head.rfind("IES", 0) == 0 || head.find("TILT") != std::string::npos;
}

}  // namespace

Photometry load_photometry(const std::string& path) {
    const std::string ext = lower_extension(path);
    const std::string text = photometry_detail::read_file(path);
    if (ext == "ldt") return parse_eulumdat(text, path);
    if (ext == "ies") return parse_ies(text, path, photometry_detail::directory_of(path));
    if (looks_like_ies(text)) return parse_ies(text, path, photometry_detail::directory_of(path));
    return parse_eulumdat(text, path);
}

}  // namespace rb
