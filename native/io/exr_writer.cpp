#include "io/exr_writer.h"

#include <sstream>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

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

}  // namespace

void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgba,
               const std::vector<float>* irradiance, const std::map<std::string, std::string>& metadata) {
    try {
        Imf::Header header(width, height);
        header.lineOrder() = Imf::DECREASING_Y;  // our row 0 is the bottom row
        for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        if (irradiance)
            for (const char* c : {"irradiance.R", "irradiance.G", "irradiance.B"})
                header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        for (const auto& [k, v] : metadata) header.insert(k, Imf::StringAttribute(v));
        Imf::FrameBuffer fb;
        // Flip rows by pointing at the last row with a negative y stride.
        const size_t xs = 4 * sizeof(float);
        const ptrdiff_t ys = -ptrdiff_t(width) * ptrdiff_t(xs);
        auto base = [&](const std::vector<float>& v, int ch) {
            return (char*)(v.data() + size_t(height - 1) * width * 4 + ch);
        };
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, base(rgba, c), xs, ys));
        const char* irr_names[] = {"irradiance.R", "irradiance.G", "irradiance.B"};
        if (irradiance)
            for (int c = 0; c < 3; ++c) fb.insert(irr_names[c], Imf::Slice(Imf::FLOAT, base(*irradiance, c), xs, ys));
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
        if (metadata)
            for (auto it = file.header().begin(); it != file.header().end(); ++it)
                if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) (*metadata)[it.name()] = s->value();
        return rgba;
    } catch (const std::exception& e) {
        throw InputError("cannot read EXR " + path + ": " + e.what());
    }
}

}  // namespace rb
