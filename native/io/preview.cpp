#include "io/preview.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include <png.h>

#include "core/errors.h"
#include "io/atomic_file.h"

namespace rb {
namespace {

float to_srgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float luminance(const float* p) { return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; }

}  // namespace

ToneMap parse_tonemap(const std::string& name) {
    if (name == "exposure") return ToneMap::Exposure;
    if (name == "reinhard") return ToneMap::Reinhard;
    throw InputError("tonemap must be 'exposure' or 'reinhard', got '" + name + "'");
}

std::vector<unsigned char> tonemap(const std::vector<float>& rgba, int width, int height, ToneMap op,
                                   float exposure) {
    const size_t n = size_t(width) * height;
    // Reinhard 2002, global: key a = 0.18 over the log-average luminance of covered pixels,
    // L_d = L (1 + L / L_white²) / (1 + L) with L_white = the largest scaled luminance.
    double log_sum = 0.0;
    size_t count = 0;
    float l_max = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        const float* p = &rgba[i * 4];
        if (p[3] <= 0.0f) continue;
        float l = luminance(p);
        log_sum += std::log(1e-6 + std::max(l, 0.0f));
        l_max = std::max(l_max, l);
        ++count;
    }
    const float l_avg = count ? float(std::exp(log_sum / double(count))) : 1.0f;
    const float scale = 0.18f / std::max(l_avg, 1e-9f) * exposure;
    const float white = std::max(l_max * scale, 1e-6f);
    std::vector<unsigned char> out(n * 4);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float* p = &rgba[(size_t(y) * width + x) * 4];
            unsigned char* o = &out[(size_t(height - 1 - y) * width + x) * 4];
            float k = exposure;
            if (op == ToneMap::Reinhard) {
                float l = std::max(luminance(p), 0.0f) * scale;
                float ld = l * (1.0f + l / (white * white)) / (1.0f + l);
                k = l > 0.0f ? ld / luminance(p) : 0.0f;
            }
            for (int c = 0; c < 3; ++c) o[c] = (unsigned char)std::lround(255.0f * to_srgb(std::max(p[c], 0.0f) * k));
            o[3] = 255;
        }
    return out;
}

void write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba8) {
    AtomicFile out(path);
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(out.temp_path().c_str(), "wb"), &std::fclose);
    if (!f) throw InputError("cannot open " + path + " for writing: " + std::strerror(errno));
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw InputError("cannot write PNG " + path);
    }
    png_init_io(png, f.get());
    png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < height; ++y) png_write_row(png, const_cast<png_bytep>(&rgba8[size_t(y) * width * 4]));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    // Every byte reached the disk (a full disk shows here, not before), then into place.
    const bool written = std::fflush(f.get()) == 0 && !std::ferror(f.get());
    const int err = errno;
    const bool closed = std::fclose(f.release()) == 0;
    if (!written || !closed) throw InputError("cannot write PNG " + path + ": " + std::strerror(written ? errno : err));
    out.commit();
}

void write_preview_png(const std::vector<float>& rgba, int width, int height, const std::string& path,
                       ToneMap op, float exposure) {
    write_png(path, width, height, tonemap(rgba, width, height, op, exposure));
}

}  // namespace rb
