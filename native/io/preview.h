// Tone mapping (paper 3: simple exposure, or Reinhard et al.'s global operator) and 8-bit
// sRGB PNG output, for the previews people look at.
#pragma once

#include <string>
#include <vector>

namespace rb {

enum class ToneMap { Exposure, Reinhard };
ToneMap parse_tonemap(const std::string& name);  // "exposure" | "reinhard"

// rgba: linear floats, row 0 = bottom. Returns 8-bit RGBA, row 0 = top (image order).
std::vector<unsigned char> tonemap(const std::vector<float>& rgba, int width, int height, ToneMap op,
                                   float exposure);
void write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba8);
void write_preview_png(const std::vector<float>& rgba, int width, int height, const std::string& path,
                       ToneMap op, float exposure);

}  // namespace rb
