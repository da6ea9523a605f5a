// Bad input raises rb::PhotometryError naming the file, the 1-based line and what was
// expected (issue 3, DESIGN.md habit 5). Fixtures are small literal strings.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "photometry/photometry.h"

namespace {

const char* kIesHead = "IESNA:LM-63-2002\n[TEST] t\n";

std::string ies(const std::string& tilt_and_data) { return kIesHead + tilt_and_data; }

// A valid Type C file: 3 vertical × 1 horizontal, data lines 4-7.
const char* kGoodBody = "TILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n0 45 90\n0\n100 70 0\n";

template <class F>
rb::PhotometryError expect_error(F&& parse) {
    try {
        parse();
    } catch (const rb::PhotometryError& e) {
        return e;
    }
    ADD_FAILURE() << "expected PhotometryError";
    return rb::PhotometryError("", 0, "");
}

TEST(PhotometryErrors, GoodIesBaselineParses) {
    const auto p = rb::parse_ies(ies(kGoodBody), "good.ies", ".");
    EXPECT_EQ(p.max_candela, 100.0);
    EXPECT_EQ(p.declared_lumens, 1000.0);
}

TEST(PhotometryErrors, IesTruncatedNamesFileAndLine) {
    const auto e = expect_error([] {
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n0 45 90\n0\n100 70\n"),
                      "cut.ies", ".");
    });
    EXPECT_EQ(e.file(), "cut.ies");
    EXPECT_NE(std::string(e.what()).find("candela"), std::string::npos) << e.what();
}

TEST(PhotometryErrors, IesNonNumberReportsItsLine) {
    const auto e = expect_error([] {
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n0 45 90\n0\n100 x7 0\n"),
                      "nan.ies", ".");
    });
    EXPECT_EQ(e.line(), 8);
    EXPECT_NE(std::string(e.what()).find("nan.ies:8: expected a candela value, found 'x7'"),
              std::string::npos)
        << e.what();
}

TEST(PhotometryErrors, IesNanAndOutOfRangeAngles) {
    expect_error([] {
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n0 45 nan\n0\n1 1 1\n"),
                      "n.ies", ".");
    });
    const auto e = expect_error([] {
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n-5 45 90\n0\n1 1 1\n"),
                      "neg.ies", ".");
    });
    EXPECT_NE(std::string(e.what()).find("vertical angle"), std::string::npos) << e.what();
    expect_error([] {  // an incomplete horizontal range (LM-63-1995 0..200)
        rb::parse_ies(
            ies("TILT=NONE\n1 1000 1 2 2 1 2 0 0 0\n1 1 10\n0 90\n0 200\n1 1\n1 1\n"), "h.ies",
            ".");
    });
}

TEST(PhotometryErrors, IesWrongCountsAndTypes) {
    expect_error([] {  // photometric type 4 does not exist
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 3 1 4 2 0 0 0\n1 1 10\n0 45 90\n0\n1 1 1\n"),
                      "t.ies", ".");
    });
    expect_error([] {  // more values declared than the file could hold
        rb::parse_ies(ies("TILT=NONE\n1 1000 1 300 300 1 2 0 0 0\n1 1 10\n0 45 90\n"), "c.ies",
                      ".");
    });
    expect_error([] { rb::parse_ies(ies("1 1000 1 3 1 1 2 0 0 0\n"), "notilt.ies", "."); });
}

TEST(PhotometryErrors, IesTiltIncludeMissingDataAndTiltFile) {
    const auto e = expect_error([] {
        rb::parse_ies(ies("TILT=INCLUDE\n1\n3\n0 45 90\n1 0.9\n"), "tilt.ies", ".");
    });
    EXPECT_EQ(e.file(), "tilt.ies");
    const auto missing = expect_error(
        [] { rb::parse_ies(ies(std::string("TILT=lamp.tlt\n") + (kGoodBody + 10)), "f.ies", "/nonexistent"); });
    EXPECT_EQ(missing.line(), 3);
    EXPECT_NE(std::string(missing.what()).find("lamp.tlt"), std::string::npos);
}

TEST(PhotometryErrors, IesTiltFileNextToTheFileIsRead) {
    const std::string dir = ::testing::TempDir();
    {
        std::ofstream tilt(dir + "/radbake_test_lamp.tlt");
        tilt << "1\n2\n0 90\n1 0.5\n";
    }
    const auto p = rb::parse_ies(ies(std::string("TILT=radbake_test_lamp.tlt\n") + (kGoodBody + 10)),
                                 "f.ies", dir);
    EXPECT_EQ(p.max_candela, 100.0);
    std::remove((dir + "/radbake_test_lamp.tlt").c_str());
}

// Minimal EULUMDAT: Isym 1, Mc 1, Ng 3 → 26 + 6 + 10 + 1 + 3 + 3 = 49 lines.
std::string ldt_lines(int isym = 1, const char* gamma2 = "90", const char* value3 = "0") {
    std::string s = "head\n1\n" + std::to_string(isym) + "\n1\n0\n3\n45\n";
    for (int i = 8; i <= 22; ++i) s += "0\n";
    s += "100\n1\n0\n1\n";                     // 23 LORL, 24 factor, 25 tilt, 26 n
    s += "1\nLED\n1000\n3000K\n1B\n10\n";      // 27-32 lamp set
    for (int i = 0; i < 10; ++i) s += "0.5\n";  // 33-42
    s += "0\n0\n45\n" + std::string(gamma2) + "\n100\n70\n" + value3 + "\n";  // 43-49
    return s;
}

TEST(PhotometryErrors, EulumdatBaselineAndLineNumbers) {
    EXPECT_NO_THROW(rb::parse_eulumdat(ldt_lines(), "ok.ldt"));
    const auto e = expect_error([] { rb::parse_eulumdat(ldt_lines(1, "90", "abc"), "v.ldt"); });
    EXPECT_EQ(e.line(), 49);
    const auto g = expect_error([] { rb::parse_eulumdat(ldt_lines(1, "190"), "g.ldt"); });
    EXPECT_EQ(g.line(), 46);
    const auto d = expect_error([] { rb::parse_eulumdat(ldt_lines(1, "40"), "d.ldt"); });
    EXPECT_NE(std::string(d.what()).find("ascending"), std::string::npos);
    const auto s = expect_error([] { rb::parse_eulumdat(ldt_lines(7), "s.ldt"); });
    EXPECT_EQ(s.line(), 3);
}

TEST(PhotometryErrors, EulumdatTruncatedAndCountMismatch) {
    std::string t = ldt_lines();
    t.resize(t.size() - 8);  // drop the last two intensities
    const auto e = expect_error([&] { rb::parse_eulumdat(t, "t.ldt"); });
    EXPECT_NE(std::string(e.what()).find("intensities"), std::string::npos) << e.what();
    // Isym 2 needs an even number of C-planes.
    std::string odd = ldt_lines(2);
    const auto o = expect_error([&] { rb::parse_eulumdat(odd.replace(odd.find("\n1\n0\n3") + 1, 1, "3"), "o.ldt"); });
    EXPECT_EQ(o.line(), 4);
}

TEST(PhotometryErrors, MissingFileAndDispatch) {
    const auto e = expect_error([] { rb::load_photometry("/nonexistent/x.ldt"); });
    EXPECT_EQ(e.file(), "/nonexistent/x.ldt");
}

}  // namespace
