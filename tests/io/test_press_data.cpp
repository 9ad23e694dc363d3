// tests/io/test_press_data.cpp — press curves and max-force tables read back: units, branches,
// tablets, line numbers, and the refusals that name the line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "io/press_data.h"

namespace tabletsim {
namespace {

std::string writeCsv(const std::string& name, const std::string& text) {
    const std::string path =
        (std::filesystem::temp_directory_path() / ("tabletsim_press_" + name + ".csv")).string();
    std::ofstream(path) << text;
    return path;
}

/// A stroke down to 2.9 mm and back: loading rows at 4.0, 3.5, 3.2, 2.9 mm, unloading at 3.0,
/// 3.1 mm.
std::string stroke(int tablet, bool lower) {
    const double z[] = {4.0, 3.5, 3.2, 2.9, 3.0, 3.1}, f[] = {0.1, 0.8, 1.6, 2.6, 0.9, 0.05};
    std::string s;
    for (int i = 0; i < 6; ++i) {
        s += std::to_string(tablet) + "," + std::to_string(z[i]) + "," + std::to_string(f[i]);
        if (lower) s += "," + std::to_string(0.8 * f[i]);
        s += "\n";
    }
    return s;
}

std::string messageOf(const std::string& path, double hMin = 2.9e-3) {
    try {
        readPressCurve(path, hMin);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(PressData, ACurveIsReadInSiUnitsWithItsBranchesAndLines) {
    const std::string path =
        writeCsv("two", "tablet,punch_position_mm,upper_force_kN,lower_force_kN\n" +
                            stroke(1, true) + "\n" + stroke(2, true));
    const CalibrationData d = readPressCurve(path, 2.9e-3);
    ASSERT_EQ(d.curve.size(), 12u);
    EXPECT_TRUE(d.isCurve());
    EXPECT_TRUE(d.curveHasLower);
    EXPECT_TRUE(d.curveHasUnloading());
    EXPECT_DOUBLE_EQ(d.curve[1].position, 3.5e-3);
    EXPECT_DOUBLE_EQ(d.curve[1].upperForce, 800.0);
    EXPECT_DOUBLE_EQ(d.curve[1].lowerForce, 640.0);
    EXPECT_EQ(d.curve[3].branch, Branch::kLoading);  // the smallest position loads
    EXPECT_EQ(d.curve[4].branch, Branch::kUnloading);
    EXPECT_EQ(d.curve[6].tablet, 2);
    EXPECT_EQ(d.curve[6].branch, Branch::kLoading);  // each tablet its own stroke
    EXPECT_EQ(d.curve[0].row, 2);
    EXPECT_EQ(d.curve[6].row, 9);  // (after the blank line 8)
    EXPECT_DOUBLE_EQ(d.minThickness(), 2.9e-3);
}

TEST(PressData, WithoutALowerForceColumnTheLowerForceIsNotANumber) {
    const std::string path =
        writeCsv("upper", "tablet,punch_position_mm,upper_force_kN\n" + stroke(1, false));
    const CalibrationData d = readPressCurve(path, 2.9e-3);
    EXPECT_FALSE(d.curveHasLower);
    EXPECT_TRUE(std::isnan(d.curve[0].lowerForce));
}

TEST(PressData, RefusalsNameTheLineAndTheFix) {
    const std::string header = "tablet,punch_position_mm,upper_force_kN\n";
    EXPECT_NE(
        messageOf(writeCsv("split", header + stroke(1, false) + stroke(2, false) + "1,3.2,0.1\n"))
            .find("line 14: tablet 1 again after other tablets; give each tablet's rows "
                  "together"),
        std::string::npos);
    EXPECT_NE(messageOf(writeCsv("empty_cell", header + "1,4.0,\n" + stroke(1, false)))
                  .find("line 2: no value in column upper_force_kN"),
              std::string::npos);
    EXPECT_NE(messageOf(writeCsv("nan", header + "1,nan,0.1\n" + stroke(1, false)))
                  .find("line 2: punch_position_mm = nan: expected a finite number"),
              std::string::npos);
    EXPECT_NE(messageOf(writeCsv("text", header + "1,4.0,0.1kN\n"))
                  .find("line 2: \"0.1kN\" in column upper_force_kN is not a number"),
              std::string::npos);
    EXPECT_NE(messageOf(writeCsv("spike", header + stroke(1, false) + "1,3.2,-0.5\n"))
                  .find("line 8: upper_force_kN = -0.5 against a maximum of 2.6 kN"),
              std::string::npos);
    EXPECT_NE(messageOf(writeCsv("deep", header + stroke(1, false)), 3.1e-3)
                  .find("goes below the config's h_min"),
              std::string::npos);
    EXPECT_NE(messageOf(writeCsv("tablet", header + "1.5,4.0,0.1\n"))
                  .find("tablet = 1.5: expected a whole number"),
              std::string::npos);
}

TEST(PressData, AMaxForceTableIsReadInSiUnits) {
    const CalibrationData d =
        readMaxForceTable(writeCsv("table", "thickness_mm,max_force_kN\n3.50,9.1\n3.17,14.8\n"));
    ASSERT_EQ(d.maxForces.size(), 2u);
    EXPECT_DOUBLE_EQ(d.maxForces[1].thickness, 3.17e-3);
    EXPECT_DOUBLE_EQ(d.maxForces[1].force, 14800.0);
    EXPECT_FALSE(d.isCurve());
    EXPECT_THROW(readMaxForceTable(writeCsv("one", "thickness_mm,max_force_kN\n3.5,9.1\n")),
                 ConfigError);
    EXPECT_THROW(readMaxForceTable(writeCsv("neg", "thickness_mm,max_force_kN\n3.5,9.1\n3.2,-1\n")),
                 ConfigError);
}

}  // namespace
}  // namespace tabletsim
