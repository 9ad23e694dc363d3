// tests/unit/test_comparison.cpp — the comparison rule of `tabletsim compare` and the golden tests
// (analysis/comparison.h): patterns, which tolerance a name gets, the allowance at its edge, what
// can never pass, and the order of the table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analysis/comparison.h"

using namespace tabletsim;

TEST(Comparison, PatternsMatchStarsAndSingleCharacters) {
    EXPECT_TRUE(matchesPattern("summary.*", "summary.S_t"));
    EXPECT_TRUE(matchesPattern("*wall_time_s", "seed1_h3.17mm/summary.fill_wall_time_s"));
    EXPECT_TRUE(matchesPattern("fields.*.solid_fraction.*",
                               "fields.max_compression.solid_fraction.integral"));
    EXPECT_TRUE(matchesPattern("series_table[?].n", "series_table[3].n"));
    EXPECT_TRUE(matchesPattern("*", ""));
    EXPECT_FALSE(matchesPattern("summary.*", "series.upper_force"));
    EXPECT_FALSE(matchesPattern("series_table[?].n", "series_table[12].n"));
    EXPECT_FALSE(matchesPattern("a*b", "a-b-c"));
}

TEST(Comparison, AnExactNameBeatsPatternsAndTheLongestPatternBeatsShorterOnes) {
    ToleranceTable t({1e-3, 0.0, false});
    t.add("summary.*", {0.1, 0.0, false});
    t.add("summary.max_*", {0.2, 0.0, false});
    t.add("summary.max_upper_force_N", {0.3, 0.0, false});
    t.add("*", {0.4, 0.0, false});
    EXPECT_DOUBLE_EQ(t.of("summary.max_upper_force_N").rtol, 0.3);
    EXPECT_DOUBLE_EQ(t.of("summary.max_lower_force_N").rtol, 0.2);
    EXPECT_DOUBLE_EQ(t.of("summary.S_t").rtol, 0.1);
    EXPECT_DOUBLE_EQ(t.of("bonds.final_count").rtol, 0.4);
    EXPECT_DOUBLE_EQ(ToleranceTable({1e-3, 0.0, false}).of("anything").rtol, 1e-3);
}

TEST(Comparison, TheAllowanceIsAtolPlusRtolTimesTheScale) {
    const ToleranceTable t({0.01, 0.5, false});
    // |b − a| = 1.5 against 0.5 + 0.01·100 = 1.5: on the edge, passes; a hair more fails.
    EXPECT_TRUE(compareNumbers(t, "q", 100.0, 101.5, 100.0).passes());
    EXPECT_NEAR(compareNumbers(t, "q", 100.0, 101.5, 100.0).excess(), 1.0, 1e-12);
    EXPECT_FALSE(compareNumbers(t, "q", 100.0, 101.6, 100.0).passes());
    // A curve's scale (its largest magnitude) in place of |a|: a small value judged by it.
    EXPECT_TRUE(compareNumbers(t, "q", 0.0, 1.4, 90.0).passes());
    EXPECT_FALSE(compareNumbers(t, "q", 0.0, 1.4, 50.0).passes());
    // With no allowance only equal values pass.
    const ToleranceTable exact;
    EXPECT_TRUE(compareNumbers(exact, "q", 0.1 + 0.2, 0.1 + 0.2, 0.3).passes());
    EXPECT_FALSE(compareNumbers(exact, "q", 0.3, 0.1 + 0.2, 0.3).passes());
    EXPECT_TRUE(std::isinf(compareNumbers(exact, "q", 0.3, 0.1 + 0.2, 0.3).excess()));
}

TEST(Comparison, MissingQuantitiesTextsAndLoneNumbersNeverPassUnlessIgnored) {
    ToleranceTable t({1e9, 1e9, false});
    t.add("ignored.*", {0.0, 0.0, true});
    EXPECT_FALSE(missingQuantity(t, "summary.S_t", "A").passes());
    EXPECT_FALSE(compareTexts(t, "summary.status", "finished", "diverged").passes());
    EXPECT_TRUE(compareTexts(t, "summary.status", "finished", "finished").passes());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(compareNumbers(t, "summary.x", 1.0, nan, 1.0).passes());
    EXPECT_TRUE(compareNumbers(t, "summary.x", nan, nan, 0.0).passes());  // null on both sides
    EXPECT_TRUE(missingQuantity(t, "ignored.wall_time_s", "B").passes());
}

TEST(Comparison, TheTableListsWhatFailsFirstWorstFirstAndCountsEverything) {
    ToleranceTable t({0.01, 0.0, false});
    t.add("time", {0.0, 0.0, true});
    std::vector<Difference> d = {
        compareNumbers(t, "fine", 1.0, 1.001, 1.0), compareNumbers(t, "bad", 1.0, 1.05, 1.0),
        compareNumbers(t, "worse", 1.0, 1.5, 1.0), compareNumbers(t, "time", 10.0, 99.0, 10.0)};
    const std::string table = differenceTable(d, 10);
    const auto worse = table.find("\nworse "), bad = table.find("\nbad "),
               fine = table.find("\nfine "), time = table.find("\ntime ");
    ASSERT_NE(worse, std::string::npos);
    EXPECT_LT(worse, bad);
    EXPECT_LT(bad, fine);
    EXPECT_LT(fine, time);
    EXPECT_NE(table.find("OUTSIDE"), std::string::npos);
    EXPECT_NE(table.find("ignored"), std::string::npos);
    EXPECT_NE(table.find("4 quantities compared, 2 outside their tolerance, 1 ignored"),
              std::string::npos);
    // Fewer rows than differences: the worst shown, every one counted.
    const std::string top = differenceTable(d, 1);
    EXPECT_NE(top.find("\nworse "), std::string::npos);
    EXPECT_EQ(top.find("\nbad "), std::string::npos);
    EXPECT_NE(top.find("4 quantities compared, 2 outside"), std::string::npos);
}
