// Low-level text handling for photometric files: line splitting that keeps blank lines,
// locale-independent number parsing, and ISO-8859-1 tolerance (FORMATS.md 1.1 and 2.1).
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <sys/stat.h>

#include "core/errors.h"
#include "photometry/detail.h"
#include "photometry/photometry.h"

namespace rb::photometry_detail {

std::string read_file(const std::string& path) {
    // A path with a NUL would be cut there by the C library: another file than was named.
    if (path.find('\0') != std::string::npos) throw PhotometryError("<path>", 0, "the path contains a NUL byte");
    // Only regular files, of bounded size: a FIFO would block forever, /dev/zero grow until
    // memory runs out, and no real luminaire file comes near the limit (the largest of the
    // corpus in ../shared/photometry is under 1 MB).
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw PhotometryError(path, 0, "cannot open the file for reading");
    if (!S_ISREG(st.st_mode)) throw PhotometryError(path, 0, "not a regular file");
    if (st.st_size > off_t(k_max_photometry_bytes))
        throw PhotometryError(path, 0, "the file is " + std::to_string(st.st_size) + " bytes; photometric files are "
                                       "limited to " + std::to_string(k_max_photometry_bytes) + " bytes");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw PhotometryError(path, 0, "cannot open the file for reading");
    std::string text(size_t(st.st_size), '\0');
    in.read(text.data(), std::streamsize(text.size()));
    if (in.bad() || size_t(in.gcount()) != text.size()) throw PhotometryError(path, 0, "read error");
    return text;
}

std::vector<std::string_view> split_lines(std::string_view text) {
    std::vector<std::string_view> lines;
    size_t start = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '\n' && text[i] != '\r') continue;
        lines.push_back(text.substr(start, i - start));
        if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        start = i + 1;
    }
    if (start < text.size()) lines.push_back(text.substr(start));
    return lines;
}

std::string_view trim(std::string_view s) {
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; };
    while (!s.empty() && blank(s.front())) s.remove_prefix(1);
    while (!s.empty() && blank(s.back())) s.remove_suffix(1);
    return s;
}

bool parse_double(std::string_view token, double& out) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    if (token.empty() || token.size() > 64) return false;
    std::string buf(token);
    if (buf.find('.') == std::string::npos) {
        const size_t comma = buf.find(',');
        if (comma != std::string::npos && buf.find(',', comma + 1) == std::string::npos)
            buf[comma] = '.';  // decimal comma (FORMATS.md 1.1, eulumdat-rs accepts it)
    }
    // from_chars rejects "inf"/"nan" spelled oddly but accepts "inf"/"nan": reject via isfinite.
    double v = 0.0;
    const char* first = buf.data();
    const char* last = buf.data() + buf.size();
    auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
    if (ec != std::errc() || ptr != last || !std::isfinite(v)) return false;
    out = v;
    return true;
}

// Length of the UTF-8 sequence starting at s[i], or 0 when it is not valid UTF-8.
static size_t utf8_sequence(std::string_view s, size_t i) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    for (size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
    return n;
}

std::string to_utf8(std::string_view bytes) {
    bool valid = true;
    for (size_t i = 0; i < bytes.size() && valid;) {
        const size_t n = utf8_sequence(bytes, i);
        valid = n != 0;
        i += n;
    }
    if (valid) return std::string(bytes);
    std::string out;
    out.reserve(bytes.size() * 2);
    for (const char ch : bytes) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x80) {
            out.push_back(ch);
        } else {  // ISO-8859-1 code point c → two UTF-8 bytes
            out.push_back(static_cast<char>(0xC0 | (c >> 6)));
            out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
        }
    }
    return out;
}

std::string directory_of(const std::string& path) {
    const size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

}  // namespace rb::photometry_detail
