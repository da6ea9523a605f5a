// Every real file in ../shared/photometry (read in place, never copied into the repo) parses,
// agrees with the flux it declares, and survives random truncation and byte flips.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <dirent.h>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "core/errors.h"
#include "photometry/photometry.h"

#ifndef RADBAKE_PHOTOMETRY_DIR
#error "the build must define RADBAKE_PHOTOMETRY_DIR (path of shared/photometry)"
#endif

namespace {

std::vector<std::string> files_in(const std::string& sub) {
    std::vector<std::string> out;
    const std::string dir = std::string(RADBAKE_PHOTOMETRY_DIR) + "/" + sub;
    if (DIR* d = opendir(dir.c_str())) {
        while (const dirent* e = readdir(d))
            if (e->d_name[0] != '.') out.push_back(dir + "/" + e->d_name);
        closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<std::string> all_files() {
    auto a = files_in("ldt");
    const auto b = files_in("ies");
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::string base(const std::string& path) { return path.substr(path.find_last_of('/') + 1); }

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void expect_well_formed(const rb::Photometry& p, const std::string& label) {
    ASSERT_FALSE(p.c_deg.empty()) << label;
    ASSERT_FALSE(p.gamma_deg.empty()) << label;
    ASSERT_EQ(p.candela.size(), p.c_deg.size() * p.gamma_deg.size()) << label;
    EXPECT_GE(p.c_deg.front(), 0.0) << label;
    EXPECT_LT(p.c_deg.back(), 360.0) << label;
    EXPECT_TRUE(std::is_sorted(p.c_deg.begin(), p.c_deg.end())) << label;
    EXPECT_TRUE(std::is_sorted(p.gamma_deg.begin(), p.gamma_deg.end())) << label;
    EXPECT_GE(p.gamma_deg.front(), 0.0) << label;
    EXPECT_LE(p.gamma_deg.back(), 180.0) << label;
    EXPECT_GT(p.max_candela, 0.0) << label;
    EXPECT_EQ(p.max_candela, *std::max_element(p.candela.begin(), p.candela.end())) << label;
    const auto& t = p.ldt;
    ASSERT_EQ(t.values.size(), static_cast<size_t>(t.width) * t.height) << label;
    EXPECT_TRUE(t.gamma_max == 90.0 || t.gamma_max == 180.0) << label;
    EXPECT_EQ(t.imax, p.max_candela) << label;
    for (const float v : t.values) ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << label;
}

// The corpus sweep is an extra: a user's clone has no ../shared beside it, and then every
// test here says so and is skipped (the parsers' own tests are test_photometry*.cpp).
class PhotometryFiles : public ::testing::Test {
protected:
    void SetUp() override {
        if (DIR* d = opendir(RADBAKE_PHOTOMETRY_DIR)) {
            closedir(d);
            return;
        }
        GTEST_SKIP() << "corpus sweep skipped: " << RADBAKE_PHOTOMETRY_DIR << " not found (no ../shared beside this clone)";
    }
};

TEST_F(PhotometryFiles, SharedDirectoryHasTheExpectedFiles) {
    EXPECT_EQ(files_in("ldt").size(), 18u);
    EXPECT_EQ(files_in("ies").size(), 20u);
}

// The file named *malformed* ends with an "END" line and a DOS Ctrl-Z after its last candela
// value. Issue 3 and FORMATS.md 2.1 both say junk after the last value is ignored, and the
// data are otherwise complete and consistent (its header states a light output ratio of
// 0.5912; the integral gives 0.593 × the declared lamp lumens). So it parses, with a warning
// naming the ignored trailer; a *truncated* copy of it must fail (see the fuzz test).
TEST_F(PhotometryFiles, EveryRealFileParses) {
    for (const auto& path : all_files()) {
        SCOPED_TRACE(base(path));
        rb::Photometry p;
        ASSERT_NO_THROW(p = rb::load_photometry(path));
        expect_well_formed(p, base(path));
        EXPECT_EQ(p.source, path);
        const bool malformed = base(path).find("malformed") != std::string::npos;
        if (malformed) {
            ASSERT_EQ(p.warnings.size(), 1u);
            EXPECT_NE(p.warnings[0].find("'END'"), std::string::npos) << p.warnings[0];
            EXPECT_NEAR(p.integrated_lumens() / p.declared_lumens, 0.5912, 0.005);
        }
    }
}

TEST_F(PhotometryFiles, MalformedFileTruncatedBeforeItsDataRaisesClearError) {
    const auto path =
        std::string(RADBAKE_PHOTOMETRY_DIR) + "/ies/renderpipeline_erco_prestandard_end_ctrlz_malformed.ies";
    std::string text = slurp(path);
    text.resize(text.find("END") - 10);
    try {
        rb::parse_ies(text, path, ".");
        FAIL() << "expected PhotometryError";
    } catch (const rb::PhotometryError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find("expected a candela value"), std::string::npos);
    }
}

// Flux agreement. EULUMDAT declares the luminaire flux as lamp flux × LORL (lines 26c, 23):
// integrated / (declared × LORL) must be within 1%. IES declares only the lamp lumens
// (lamps × lumens per lamp), so integrated / declared is the luminaire's light output ratio:
// it must not exceed 1 (+0.5%), and where the ratio is known from elsewhere it is checked.
// Exceptions (placeholder or toy data, not parser faults):
//   holg_template_isym1_empty_textlines.ldt   template: 1 lm lamp, near-zero table, LORL 0
//   dlippok_isym1_three_lamp_sets.ldt         synthetic table (0.905 of LORL 100%)
//   holg_tilt_include_synthetic_lm63_2002.ies synthetic: 1000 lm lamp, table integrates to 3.2 klm
//   lm63_2002_spec_example_tilt_include_typec.ies  the LM-63 document's example numbers (1.97)
//   luxpy_lm63_1986_style_no_version_line.ies test file, 1.06 of its lamp lumens
const std::map<std::string, double> kKnownRatio = {
    // The same ERCO Trion as the LDT file, whose LORL is 41%.
    {"luxpy_erco_trion_v0to180_h0to180.ies", 0.41},
    {"renderpipeline_erco_prestandard_end_ctrlz_malformed.ies", 0.5912},  // header text
};
const char* kFluxExceptions[] = {
    "holg_template_isym1_empty_textlines.ldt", "dlippok_isym1_three_lamp_sets.ldt",
    "holg_tilt_include_synthetic_lm63_2002.ies", "lm63_2002_spec_example_tilt_include_typec.ies",
    "luxpy_lm63_1986_style_no_version_line.ies"};

TEST_F(PhotometryFiles, IntegratedLumensAgreeWithDeclared) {
    std::printf("%-58s %10s %6s %10s %7s\n", "file", "declared", "LOR", "integrated", "ratio");
    for (const auto& path : all_files()) {
        const auto p = rb::load_photometry(path);
        const double integrated = p.integrated_lumens();
        if (p.declared_lumens <= 0.0) {
            std::printf("%-58s %10s %6s %10.1f %7s\n", base(path).c_str(), "absolute", "-",
                        integrated, "-");
            continue;
        }
        const double ratio = integrated / p.declared_lumens;
        std::printf("%-58s %10.1f %6.3f %10.1f %7.4f\n", base(path).c_str(), p.declared_lumens,
                    p.light_output_ratio, integrated, ratio);
        const std::string name = base(path);
        if (std::find(std::begin(kFluxExceptions), std::end(kFluxExceptions), name) !=
            std::end(kFluxExceptions))
            continue;
        if (p.light_output_ratio > 0.0)
            EXPECT_NEAR(ratio / p.light_output_ratio, 1.0, 0.01) << name;
        else
            EXPECT_LE(ratio, 1.005) << name;
        const auto known = kKnownRatio.find(name);
        if (known != kKnownRatio.end()) {
            EXPECT_NEAR(ratio, known->second, 0.005) << name;
        }
    }
}

// With the automatic resolution the texture contains every angle of a regular file, so the
// GPU-style lookup equals the piecewise-linear reading of the file; irregular grids (capped
// at 0.25° steps, Type B resampling) stay within 1% of the peak.
TEST_F(PhotometryFiles, TextureLookupReproducesTheFileGrid) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const auto& path : all_files()) {
        const auto p = rb::load_photometry(path);
        double worst = 0.0;
        for (int k = 0; k < 500; ++k) {
            const double c = 360.0 * u(rng), g = p.ldt.gamma_max * u(rng);
            worst = std::max(worst, std::fabs(p.intensity(c, g) - p.raw_intensity(c, g)));
        }
        EXPECT_LT(worst / p.max_candela, 0.01) << base(path);
        // Texel centres sit exactly on the grid angles.
        for (size_t j = 0; j < p.c_deg.size(); j += 7)
            for (size_t i = 0; i < p.gamma_deg.size(); i += 5)
                if (p.gamma_deg[i] <= p.ldt.gamma_max) {
                    EXPECT_NEAR(p.intensity(p.c_deg[j], p.gamma_deg[i]),
                                p.candela[j * p.gamma_deg.size() + i], 0.01 * p.max_candela)
                        << base(path);
                }
    }
}

TEST_F(PhotometryFiles, EulumdatAndIesOfTheSameLuminaireAgree) {
    const std::string dir = RADBAKE_PHOTOMETRY_DIR;
    const auto a = rb::load_photometry(dir + "/ldt/luxpy_erco_trion_isym2_nc24_ng37_0to180.ldt");
    const auto b = rb::load_photometry(dir + "/ies/luxpy_erco_trion_v0to180_h0to180.ies");
    EXPECT_NEAR(a.integrated_lumens(), b.integrated_lumens(), 0.005 * a.integrated_lumens());
    for (double c = 0; c < 360; c += 37)
        for (double g = 0; g <= 180; g += 13)
            EXPECT_NEAR(a.intensity(c, g), b.intensity(c, g), 0.01 * a.max_candela);
}

// Random truncations and byte flips: only PhotometryError may escape, results that do parse
// are well formed, and the whole run is bounded (seeded, fixed iteration count).
TEST_F(PhotometryFiles, FuzzTruncationsAndByteFlips) {
    std::mt19937 rng(20240611);
    const std::string alphabet = "0123456789-+.,eE \t\r\n[]=TILTNONEINCLUDEnaninf\x1a\xff\xe9";
    const auto start = std::chrono::steady_clock::now();
    int parsed = 0, rejected = 0;
    for (const auto& path : all_files()) {
        const std::string original = slurp(path);
        const bool is_ies = path.size() > 4 && path.substr(path.size() - 4) == ".ies";
        for (int it = 0; it < 40; ++it) {
            std::string text = original;
            if (it % 2 == 0) {
                text.resize(std::uniform_int_distribution<size_t>(0, text.size())(rng));
            } else {
                const int flips = std::uniform_int_distribution<int>(1, 8)(rng);
                for (int f = 0; f < flips && !text.empty(); ++f)
                    text[std::uniform_int_distribution<size_t>(0, text.size() - 1)(rng)] =
                        alphabet[std::uniform_int_distribution<size_t>(0, alphabet.size() - 1)(rng)];
            }
            try {
                const auto p = is_ies ? rb::parse_ies(text, path, "/nonexistent")
                                      : rb::parse_eulumdat(text, path);
                expect_well_formed(p, base(path));
                ++parsed;
            } catch (const rb::PhotometryError& e) {
                EXPECT_EQ(e.file(), path);
                ++rejected;
            }
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_GT(rejected, 100);
    EXPECT_GT(parsed, 50);
    EXPECT_LT(seconds, 60.0);
}

}  // namespace
