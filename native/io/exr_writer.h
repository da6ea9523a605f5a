// OpenEXR output: float (32-bit) linear pages with metadata (settings, iterations,
// convergence, device) so a baked file says how it was made.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/result.h"

namespace rb {

// How a file is stored. Both codecs are lossless; half float keeps ~3 significant digits and
// refuses values beyond its range (65504) rather than writing infinities.
struct ExrOptions {
    bool half = false;
    std::string compression = "zip";  // "zip", "piz" or "none"
};

// channels: "R","G","B","A" from rgba plus optional layer "irradiance.R/G/B" (row 0 = bottom
// of the image, as GL and Blender store it; written top row first as EXR expects).
void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgba,
               const std::vector<float>* irradiance, const std::map<std::string, std::string>& metadata,
               const ExrOptions& options = {});

// One file per page: <prefix>_page<k>.exr. Returns the paths written.
std::vector<std::string> write_result_exr(const Result& result, const std::string& prefix);

// Reads back RGBA (row 0 = bottom) and the string metadata, plus "exr:compression" and
// "exr:pixel_type" (of channel R) from the header, so callers can check how it was stored.
std::vector<float> read_exr(const std::string& path, int& width, int& height,
                            std::map<std::string, std::string>* metadata = nullptr);

}  // namespace rb
