#include "io/exr_writer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include "core/errors.h"
#include "io/atomic_file.h"

namespace rb {
namespace {

std::map<std::string, std::string> stats_metadata(const Result& r, int page) {
    const Stats& s = r.stats;
    std::ostringstream conv, emitted;
    conv.precision(9);
    conv << s.shot_fraction;
    emitted.precision(9);
    emitted << s.emitted_power;
    std::map<std::string, std::string> md = {
        {"radbake:iterations", std::to_string(s.iterations)},
        {"radbake:convergence", conv.str()},
        {"radbake:stop_reason", s.stop_reason},
        {"radbake:elements", std::to_string(s.elements)},
        {"radbake:emitted_power", emitted.str()},
        {"radbake:units", s.units == "photometric" ? "lm/m2" : "W/m2"},
        {"radbake:mesh", std::to_string(r.pages[page].mesh)},
        {"radbake:page", std::to_string(page)},
    };
    for (const auto& [k, v] : s.gpu) md["radbake:gpu_" + k] = v;
    return md;
}

Imf::Compression parse_compression(const std::string& name) {
    if (name == "zip") return Imf::ZIP_COMPRESSION;
    if (name == "piz") return Imf::PIZ_COMPRESSION;
    if (name == "none") return Imf::NO_COMPRESSION;
    throw InputError("EXR compression must be 'zip', 'piz' or 'none', got '" + name + "'");
}

const char* compression_name(Imf::Compression c) {
    switch (c) {
        case Imf::ZIP_COMPRESSION: return "zip";
        case Imf::PIZ_COMPRESSION: return "piz";
        case Imf::NO_COMPRESSION: return "none";
        default: return "other";
    }
}

// Half float holds at most 65504: a brighter texel would be stored as infinity.
void check_half_range(const std::vector<float>& v, const std::string& path) {
    float peak = 0.0f;
    for (float x : v) peak = std::max(peak, std::fabs(x));
    if (peak > 65504.0f) {
        std::ostringstream msg;
        msg << "cannot write EXR " << path << " as half float: a value of " << peak
            << " exceeds half's range (65504); write it as float";
        throw InputError(msg.str());
    }
}

}  // namespace

void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgba,
               const std::vector<float>* irradiance, const std::map<std::string, std::string>& metadata,
               const ExrOptions& options) {
    check_path(path, "EXR path");
    const Imf::Compression compression = parse_compression(options.compression);
    if (rgba.size() != size_t(width) * size_t(height) * 4 || (irradiance && irradiance->size() != rgba.size()))
        throw InputError("EXR " + path + ": pixel data does not match " + std::to_string(width) + "x" +
                         std::to_string(height));
    if (options.half) {
        check_half_range(rgba, path);
        if (irradiance) check_half_range(*irradiance, path);
    }
    // The frame buffer stays float; OpenEXR converts to the channels' type on write.
    const Imf::PixelType stored = options.half ? Imf::HALF : Imf::FLOAT;
    try {
        Imf::Header header(width, height);
        header.lineOrder() = Imf::DECREASING_Y;  // our row 0 is the bottom row
        header.compression() = compression;
        for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::Channel(stored));
        if (irradiance)
            for (const char* c : {"irradiance.R", "irradiance.G", "irradiance.B"})
                header.channels().insert(c, Imf::Channel(stored));
        for (const auto& [k, v] : metadata) header.insert(k, Imf::StringAttribute(v));
        // Uncompressed files need the frame buffer in the channels' own type, so half
        // output is converted here rather than by OpenEXR.
        std::vector<half> rgba_h, irr_h;
        if (options.half) {
            rgba_h.assign(rgba.begin(), rgba.end());
            if (irradiance) irr_h.assign(irradiance->begin(), irradiance->end());
        }
        Imf::FrameBuffer fb;
        const size_t xs = 4 * (options.half ? sizeof(half) : sizeof(float));
        // Flip rows by pointing at the last row with a negative y stride.
        const ptrdiff_t ys = -ptrdiff_t(width) * ptrdiff_t(xs);
        const size_t last_row = size_t(height - 1) * size_t(width) * 4;
        auto slice = [&](const std::vector<float>& f, const std::vector<half>& h, int ch) {
            char* p = options.half ? (char*)(h.data() + last_row + ch) : (char*)(f.data() + last_row + ch);
            return Imf::Slice(stored, p, xs, ys);
        };
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) fb.insert(names[c], slice(rgba, rgba_h, c));
        const char* irr_names[] = {"irradiance.R", "irradiance.G", "irradiance.B"};
        if (irradiance)
            for (int c = 0; c < 3; ++c) fb.insert(irr_names[c], slice(*irradiance, irr_h, c));
        AtomicFile out(path);
        {
            Imf::OutputFile file(out.temp_path().c_str(), header);
            file.setFrameBuffer(fb);
            file.writePixels(height);
        }  // closed (and flushed) here; OpenEXR throws on a failed write
        out.commit();
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError("cannot write EXR " + path + ": " + e.what());
    }
}

std::vector<std::string> write_result_exr(const Result& result, const std::string& prefix) {
    std::vector<std::string> paths;
    for (size_t p = 0; p < result.pages.size(); ++p) {
        const int size = result.pages[p].size;
        std::string path = prefix + "_page" + std::to_string(p) + ".exr";
        // One page's images at a time (made from the per-element answer).
        const std::vector<float> radiosity = result.page_image(int(p), false);
        const std::vector<float> irradiance = result.page_image(int(p), true);
        write_exr(path, size, size, radiosity, &irradiance, stats_metadata(result, int(p)));
        paths.push_back(path);
    }
    return paths;
}

std::vector<float> read_exr(const std::string& path, int& width, int& height,
                            std::map<std::string, std::string>* metadata) {
    try {
        Imf::InputFile file(path.c_str());
        const auto& dw = file.header().dataWindow();
        width = dw.max.x - dw.min.x + 1;
        height = dw.max.y - dw.min.y + 1;
        std::vector<float> rgba(size_t(width) * height * 4, 0.0f);
        Imf::FrameBuffer fb;
        const size_t xs = 4 * sizeof(float);
        const ptrdiff_t ys = -ptrdiff_t(width) * ptrdiff_t(xs);
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c)
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(rgba.data() + size_t(height - 1) * width * 4 + c) -
                                                       (dw.min.x * ptrdiff_t(xs) + dw.min.y * ys), xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        if (metadata) {
            for (auto it = file.header().begin(); it != file.header().end(); ++it)
                if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) (*metadata)[it.name()] = s->value();
            (*metadata)["exr:compression"] = compression_name(file.header().compression());
            const Imf::Channel* r = file.header().channels().findChannel("R");
            (*metadata)["exr:pixel_type"] = !r ? "missing" : r->type == Imf::HALF ? "half" : r->type == Imf::FLOAT ? "float" : "uint";
        }
        return rgba;
    } catch (const std::exception& e) {
        throw InputError("cannot read EXR " + path + ": " + e.what());
    }
}

}  // namespace rb
