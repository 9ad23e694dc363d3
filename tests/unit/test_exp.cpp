// tests/unit/test_exp.cpp — reproducibleExp (core/exp.h) against the long-double exponential: at
// most 1 ulp off over the whole double range, exact where Eq. 1 needs it, std::exp's limits; and
// glibcExp (core/glibc_exp.h) against std::exp, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/exp.h"
#include "core/glibc_exp.h"
#include "engine/kernels/kernels.h"

using namespace tabletsim;

namespace {
/// |reproducibleExp(x) − e^x| in units of the last place of the double nearest e^x.
double ulpError(double x) {
    const long double exact = std::exp(static_cast<long double>(x));
    const double nearest = static_cast<double>(exact);
    const double ulp = std::nextafter(nearest, std::numeric_limits<double>::infinity()) - nearest;
    return static_cast<double>(std::fabs(static_cast<long double>(reproducibleExp(x)) - exact) /
                               static_cast<long double>(ulp));
}
}  // namespace

TEST(ReproducibleExp, IsWithinOneUlpOverItsRange) {
    std::mt19937_64 rng(7);
    // The whole range, the contact law's arguments a·δ (0 … ~20), and tiny arguments.
    std::uniform_real_distribution<double> wide(-708.0, 709.0), law(0.0, 20.0), tiny(-1e-6, 1e-6);
    double worst = 0.0;
    for (int n = 0; n < 300000; ++n)
        for (double x : {wide(rng), law(rng), tiny(rng), std::ldexp(law(rng), -40)})
            worst = std::max(worst, ulpError(x));
    // Bound from the construction: table entry ½ ulp + the final add ½ ulp + the polynomial's
    // ~1e-3 ulp. Measured worst 1.005 ulp over 1.6e7 arguments.
    EXPECT_LE(worst, 1.01);
    EXPECT_GT(worst, 0.5) << "a correctly rounded result everywhere would be a surprise";
}

TEST(ReproducibleExp, IsExactWhereItMustBe) {
    EXPECT_EQ(reproducibleExp(0.0), 1.0);  // f(0) = k·0 + A·(e⁰ − 1) = 0 exactly
    EXPECT_EQ(reproducibleExp(-0.0), 1.0);
    // Near the table's seams (x = j·ln2/64, where the reduction switches entry) as accurate as
    // anywhere: the argument reduction does not lose bits there.
    for (int j = -640; j <= 640; ++j) {
        double x = j * 0.010830424696249145;  // ln2/64
        for (int s = 0; s < 4; ++s, x = std::nextafter(x, 1e9)) EXPECT_LE(ulpError(x), 1.01) << x;
    }
}

TEST(ReproducibleExp, CoversTheWholeDoubleRange) {
    // Near overflow, and results down into the subnormals (the ulp there is 2^−1074).
    for (double x : {709.78, 709.0, 705.5, -700.0, -708.3, -720.0, -744.0})
        EXPECT_LE(ulpError(x), 1.01) << x;
    EXPECT_EQ(reproducibleExp(709.8), std::numeric_limits<double>::infinity());
    EXPECT_EQ(reproducibleExp(std::numeric_limits<double>::infinity()),
              std::numeric_limits<double>::infinity());
    EXPECT_EQ(reproducibleExp(-746.0), 0.0);
    EXPECT_EQ(reproducibleExp(-std::numeric_limits<double>::infinity()), 0.0);
    EXPECT_TRUE(std::isnan(reproducibleExp(std::numeric_limits<double>::quiet_NaN())));
}

// glibcExp is glibc's exp written out: on this platform (Debian 12, glibc 2.36, a processor with
// FMA and AVX2, where libm runs its FMA variant) every result must have std::exp's bits, which is
// what lets the contact and wall kernels take Eq. 1's exponentials in vector lanes and still give
// the scalar path's bits. Elsewhere the kernels' own check (vectorExpMatchesLibm) turns it off;
// this test then says so by failing.
TEST(GlibcExp, GivesStdExpsBitsOnItsMainPath) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> main(-511.99, 511.99), law(0.0, 20.0);
    auto same = [](double x) {
        return std::bit_cast<std::uint64_t>(glibcExp(x)) ==
               std::bit_cast<std::uint64_t>(std::exp(x));
    };
    int differ = 0;
    for (int n = 0; n < 400000; ++n)
        for (double x : {main(rng), law(rng), -law(rng), std::ldexp(law(rng), -20 - n % 40)})
            differ += !same(x);
    // The seams: below 2^-54 glibc returns 1 + x; the table's 128 steps of ln2/128.
    for (double x : {0.0, -0.0, 0x1p-54, -0x1p-54, 0x1.fffffffffffffp-55, 0x1p-60, 1e-300})
        differ += !same(x);
    for (int k = -1000; k <= 1000; ++k) {
        const double seam = k * 0x1.62e42fefa39efp-8;  // k·ln2/128
        for (double x : {seam, std::nextafter(seam, -1e9), std::nextafter(seam, 1e9)})
            differ += !same(x);
    }
    EXPECT_EQ(differ, 0) << "glibcExp no longer follows this libm's exp";
    EXPECT_TRUE(vectorExpMatchesLibm()) << "the kernels' check disagrees with this test";
    EXPECT_TRUE(glibcExpCovers(511.9) && glibcExpCovers(-511.9));
    EXPECT_FALSE(glibcExpCovers(512.0) || glibcExpCovers(-600.0) ||
                 glibcExpCovers(std::numeric_limits<double>::quiet_NaN()));
}
