// tests/unit/test_golden_helper.cpp — the tolerance rule itself: it must reject what is out of
// tolerance.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "support/golden.h"

using namespace tabletsim::testing;

TEST(Golden, RuleAcceptsWithinAndRejectsBeyond) {
    EXPECT_TRUE(withinTolerance(1.0 + 0.9e-3, 1.0, 1e-3, 0.0));
    EXPECT_FALSE(withinTolerance(1.0 + 1.1e-3, 1.0, 1e-3, 0.0));  // must fail: 1.1e-3 > rtol
    EXPECT_TRUE(withinTolerance(0.5e-9, 0.0, 1e-3, 1e-9));
    EXPECT_FALSE(withinTolerance(2e-9, 0.0, 1e-3, 1e-9));  // must fail: atol governs at zero
    EXPECT_FALSE(withinTolerance(-1.0, 1.0, 1.0, 0.0));    // |−1 − 1| = 2 > 1·|1|
}

// A golden file compared with values just outside its stored tolerance reports them (the rule is
// applied against the stored value, never the value against itself).
TEST(Golden, FileComparisonReportsOutOfToleranceValues) {
    const std::string path =
        (std::filesystem::temp_directory_path() / "tabletsim_golden_helper.json").string();
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("{\"force\": {\"values\": [10.0, 20.0], \"rtol\": 0.01, \"atol\": 0.0}}\n", f);
    std::fclose(f);
    EXPECT_TRUE(compareGolden(path, {{"force", {10.05, 19.9}, 0.01, 0.0}}).empty());
    const auto problems = compareGolden(path, {{"force", {10.2, 20.0}, 0.01, 0.0}});
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_NE(problems[0].find("force[0]"), std::string::npos);
    EXPECT_EQ(compareGolden(path, {{"force", {10.0}, 0.01, 0.0}}).size(), 1u);   // wrong length
    EXPECT_EQ(compareGolden(path, {{"missing", {1.0}, 0.01, 0.0}}).size(), 1u);  // unknown quantity
    std::filesystem::remove(path);
}
