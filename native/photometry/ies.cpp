// IES LM-63 (1986-style, IESNA91, 1995, 2002, 2019) reader. Structure: FORMATS.md 2.1;
// ranges and symmetries: FORMATS.md 2.2. Everything after the TILT line is one stream of
// numbers separated by blanks, commas or line breaks (LM-63-2002 §"delimiters").
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <string_view>

#include "core/errors.h"
#include "photometry/detail.h"

namespace rb {
namespace {

namespace pd = photometry_detail;
using pd::CSymmetry;

// Reads numbers one token at a time so that junk after the last value is never looked at.
class NumberStream {
public:
    NumberStream(std::vector<std::string_view> lines, size_t first_line, std::string name)
        : m_lines(std::move(lines)), m_line(first_line), m_name(std::move(name)) {}

    int line() const { return static_cast<int>(m_line) + 1; }
    const std::string& name() const { return m_name; }
    [[noreturn]] void fail(const std::string& what) const {
        throw PhotometryError(m_name, line(), what);
    }
    double next(const char* what) {
        const std::string_view tok = next_token();
        if (tok.empty()) fail(std::string("file ends; expected ") + what);
        double v = 0.0;
        if (!pd::parse_double(tok, v))
            fail(std::string("expected ") + what + ", found '" + pd::to_utf8(tok.substr(0, 40)) +
                 "'");
        return v;
    }
    int next_int(const char* what, int lo, int hi) {
        const double v = next(what);
        if (v != std::floor(v) || v < lo || v > hi)
            fail(std::string("expected ") + what + " (an integer in " + std::to_string(lo) +
                 ".." + std::to_string(hi) + "), found " + std::to_string(v));
        return static_cast<int>(v);
    }
    // Rest of the file after the last value, for a warning (LM-63 says nothing may follow).
    std::string_view peek_rest() {
        const size_t keep_line = m_line, keep_pos = m_pos;
        const std::string_view tok = next_token();
        m_line = keep_line;
        m_pos = keep_pos;
        return tok;
    }
    size_t bytes_left() const {
        size_t n = 0;
        for (size_t l = m_line; l < m_lines.size(); ++l) n += m_lines[l].size() + 1;
        return n;
    }

private:
    std::string_view next_token() {
        auto sep = [](char c) { return c == ',' || std::isspace(static_cast<unsigned char>(c)); };
        while (m_line < m_lines.size()) {
            const std::string_view l = m_lines[m_line];
            while (m_pos < l.size() && sep(l[m_pos])) ++m_pos;
            if (m_pos == l.size()) { ++m_line; m_pos = 0; continue; }
            const size_t start = m_pos;
            while (m_pos < l.size() && !sep(l[m_pos])) ++m_pos;
            return l.substr(start, m_pos - start);
        }
        return {};
    }
    std::vector<std::string_view> m_lines;
    size_t m_line;
    size_t m_pos = 0;
    std::string m_name;
};

std::string upper(std::string_view s) {
    std::string u(s);
    for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return u;
}

// "IES LM-63-<year>" from the first line; no version line means the 1986 free-text header.
std::string format_of(std::string_view first_line) {
    std::string u = upper(pd::trim(first_line));
    u.erase(std::remove(u.begin(), u.end(), ' '), u.end());
    if (u.rfind("IESNA91", 0) == 0) return "IES LM-63-1991";
    const size_t at = u.find("LM-63-");
    if (u.rfind("IES", 0) == 0 && at != std::string::npos && u.size() >= at + 10)
        return "IES LM-63-" + u.substr(at + 6, 4);
    return "IES LM-63-1986";
}

// Index of the TILT= line; collects [KEYWORD] lines ([MORE] continues the previous one).
size_t read_header(const std::vector<std::string_view>& lines, size_t first, Photometry& p,
                   std::string& tilt) {
    for (size_t i = first; i < lines.size(); ++i) {
        const std::string_view l = pd::trim(lines[i]);
        const std::string u = upper(l.substr(0, 4));
        if (u == "TILT") {
            std::string_view rest = pd::trim(l.substr(4));
            if (!rest.empty() && rest.front() == '=') {
                tilt = std::string(pd::trim(rest.substr(1)));
                return i;
            }
        }
        const size_t close = l.find(']');
        if (l.empty() || l.front() != '[' || close == std::string_view::npos) continue;
        const std::string key = upper(l.substr(1, close - 1));
        const std::string text = pd::to_utf8(pd::trim(l.substr(close + 1)));
        if (key == "MORE" && !p.keywords.empty())
            p.keywords.back().second += "\n" + text;
        else
            p.keywords.emplace_back(key, text);
    }
    throw PhotometryError(p.source, static_cast<int>(lines.size()),
                          "file ends; expected a TILT= line before the photometric data");
}

// TILT block: lamp-to-luminaire geometry, N, N angles, N factors. Only skipped: tilt factors
// describe output against mounting tilt, not the distribution (FORMATS.md 2.1, item 3).
void skip_tilt_block(NumberStream& s) {
    s.next_int("the lamp-to-luminaire geometry (1, 2 or 3)", 1, 3);
    const int n = s.next_int("the number of tilt angles", 0, 100000);
    for (int i = 0; i < n; ++i) s.next("a tilt angle");
    for (int i = 0; i < n; ++i) s.next("a tilt multiplying factor");
}

void read_tilt_file(const std::string& tilt, const std::string& directory, int tilt_line,
                    const std::string& name) {
    // Only a file next to the IES file (LM-63: TILT=<filename>): a folder part ('..', an
    // absolute path) would let a luminaire file name any readable file on the machine.
    if (tilt.empty() || tilt == "." || tilt == ".." || tilt.find_first_of("/\\") != std::string::npos ||
        tilt.find('\0') != std::string::npos)
        throw PhotometryError(name, tilt_line,
                              "TILT=<file> must name a file next to the IES file, without folders");
    const std::string path = directory + "/" + tilt;
    std::ifstream probe(path, std::ios::binary);
    if (!probe)
        throw PhotometryError(name, tilt_line,
                              "TILT=" + tilt + ": expected the tilt file next to the IES file, "
                              "but '" + path + "' cannot be opened");
    const std::string text = pd::read_file(path);  // its errors name the path, not content
    try {
        NumberStream s(pd::split_lines(text), 0, path);
        skip_tilt_block(s);
    } catch (const PhotometryError& e) {
        // The reason, never the file's content: it is not the luminaire file the user named.
        throw PhotometryError(name, tilt_line, "TILT=" + tilt + ": not a valid tilt block (its line " +
                                                   std::to_string(e.line()) + ")");
    }
}

struct IesHeader {
    double lamps = 0, lumens = 0, multiplier = 1;
    int nv = 0, nh = 0, type = 1;
};

IesHeader read_numbers_header(NumberStream& s) {
    IesHeader h;
    h.lamps = s.next("the number of lamps");
    h.lumens = s.next("the lumens per lamp (-1 = absolute)");
    h.multiplier = s.next("the candela multiplier");
    if (!(h.multiplier > 0.0)) s.fail("expected a positive candela multiplier");
    h.nv = s.next_int("the number of vertical angles", 1, 100000);
    h.nh = s.next_int("the number of horizontal angles", 1, 100000);
    h.type = s.next_int("the photometric type (1 = C, 2 = B, 3 = A)", 1, 3);
    s.next_int("the units type (1 = feet, 2 = metres)", 1, 2);
    for (const char* what : {"the luminous width", "the luminous length", "the luminous height",
                             "the ballast factor", "the ballast-lamp / file-generation factor",
                             "the input watts"})
        s.next(what);
    const size_t need = static_cast<size_t>(h.nv) + h.nh + static_cast<size_t>(h.nv) * h.nh;
    if (need > s.bytes_left() / 2 + 1)
        s.fail("file too short for " + std::to_string(h.nv) + " vertical × " +
               std::to_string(h.nh) + " horizontal angles");
    return h;
}

std::vector<double> read_ascending(NumberStream& s, int n, double lo, double hi,
                                   const char* what) {
    std::vector<double> a;
    for (int i = 0; i < n; ++i) {
        const double v = s.next(what);
        if (v < lo || v > hi)
            s.fail(std::string("expected ") + what + " within [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], found " + std::to_string(v));
        if (!a.empty() && !(v > a.back()))
            s.fail(std::string("expected ") + what + "s in ascending order");
        a.push_back(v);
    }
    return a;
}

// LM-63-2002: the last horizontal angle sets the lateral symmetry (FORMATS.md 2.2).
CSymmetry type_c_symmetry(const std::vector<double>& h, NumberStream& s) {
    const double first = h.front(), last = h.back();
    if (h.size() == 1) return CSymmetry::rotational;
    if (first == 0.0 && last == 90.0) return CSymmetry::quadrant;
    if (first == 0.0 && last == 180.0) return CSymmetry::mirror_c0_c180;
    if (first == 90.0 && last == 270.0) return CSymmetry::mirror_c90_c270_back;
    if (first == 0.0 && last == 360.0) return CSymmetry::none;
    // A full circle written without the repeated 360 plane (0, 5, ..., 355): the closing gap
    // equals the last spacing. Anything else above 180 is an incomplete LM-63-1995 range.
    const double last_gap = last - h[h.size() - 2];
    if (first == 0.0 && last > 180.0 && std::fabs(360.0 - last - last_gap) < 1e-3)
        return CSymmetry::none;
    s.fail("horizontal angles " + std::to_string(first) + ".." + std::to_string(last) +
           ": expected 0, 0-90, 0-180, 0-360 or 90-270 (incomplete distribution)");
}

}  // namespace

Photometry parse_ies(const std::string& text, const std::string& name,
                     const std::string& directory) {
    Photometry p;
    p.source = name;
    const auto lines = pd::split_lines(text);
    if (lines.empty()) throw PhotometryError(name, 1, "empty file; expected an IES header");
    p.format = format_of(lines[0]);
    const size_t first = p.format == "IES LM-63-1986" ? 0 : 1;
    std::string tilt;
    const size_t tilt_index = read_header(lines, first, p, tilt);
    NumberStream s(lines, tilt_index + 1, name);
    const std::string tilt_u = upper(tilt);
    if (tilt_u == "INCLUDE")
        skip_tilt_block(s);
    else if (tilt_u != "NONE")
        read_tilt_file(tilt, directory, static_cast<int>(tilt_index) + 1, name);

    const IesHeader h = read_numbers_header(s);
    const bool type_c = h.type == 1;
    const int data_line = s.line();
    const auto v = type_c ? read_ascending(s, h.nv, 0.0, 180.0, "a vertical angle")
                          : read_ascending(s, h.nv, -180.0, 180.0, "a vertical angle");
    const auto hz = type_c ? read_ascending(s, h.nh, 0.0, 360.0, "a horizontal angle")
                           : read_ascending(s, h.nh, -90.0, 90.0, "a horizontal angle");
    const CSymmetry sym = type_c ? type_c_symmetry(hz, s) : CSymmetry::none;
    std::vector<double> cd(static_cast<size_t>(h.nv) * h.nh);
    for (double& value : cd) {
        value = s.next("a candela value") * h.multiplier;
        if (value < 0.0) s.fail("expected a non-negative candela value");
    }
    const std::string_view junk = s.peek_rest();
    if (!junk.empty())
        p.warnings.push_back("ignored text after the last candela value, from line " +
                             std::to_string(s.line()) + ": '" + pd::to_utf8(junk.substr(0, 20)) +
                             "'");
    if (type_c) {
        std::vector<double> stored_h = hz;
        if (sym == CSymmetry::none && stored_h.back() == 360.0) {
            stored_h.pop_back();  // 360 repeats 0
            cd.resize(stored_h.size() * static_cast<size_t>(h.nv));
        }
        p.gamma_deg = v;
        if (pd::first_outside_domain(sym, stored_h) >= 0)
            throw PhotometryError(name, data_line, "horizontal angles outside their symmetry range");
        pd::expand_c_planes(sym, stored_h, cd, static_cast<size_t>(h.nv), p);
    } else {
        pd::convert_type_ab(h.type, hz, v, cd, p);
    }
    p.declared_lumens = h.lumens > 0.0 && h.lamps > 0.0 ? h.lamps * h.lumens : -1.0;
    pd::finalize(p, data_line);
    return p;
}

Photometry load_ies(const std::string& path) {
    return parse_ies(pd::read_file(path), path, pd::directory_of(path));
}

}  // namespace rb
