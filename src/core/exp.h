// core/exp.h — an exponential built from IEEE-754 adds and multiplies only: inlined, within 1 ulp,
// branch-free, and the same bits on every machine and vector width (no libm variant chosen at load
// time).
#pragma once

#include <array>
#include <bit>
#include <cstdint>

namespace tabletsim {

namespace detail {

/// 2^(j/64), j = 0..63, each correctly rounded (computed with 50 decimal digits).
inline constexpr std::array<double, 64> kExp2Table = {
    0x1.0000000000000p+0, 0x1.02c9a3e778061p+0, 0x1.059b0d3158574p+0, 0x1.0874518759bc8p+0,
    0x1.0b5586cf9890fp+0, 0x1.0e3ec32d3d1a2p+0, 0x1.11301d0125b51p+0, 0x1.1429aaea92de0p+0,
    0x1.172b83c7d517bp+0, 0x1.1a35beb6fcb75p+0, 0x1.1d4873168b9aap+0, 0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0, 0x1.26b4565e27cddp+0, 0x1.29e9df51fdee1p+0, 0x1.2d285a6e4030bp+0,
    0x1.306fe0a31b715p+0, 0x1.33c08b26416ffp+0, 0x1.371a7373aa9cbp+0, 0x1.3a7db34e59ff7p+0,
    0x1.3dea64c123422p+0, 0x1.4160a21f72e2ap+0, 0x1.44e086061892dp+0, 0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0, 0x1.4f9b2769d2ca7p+0, 0x1.5342b569d4f82p+0, 0x1.56f4736b527dap+0,
    0x1.5ab07dd485429p+0, 0x1.5e76f15ad2148p+0, 0x1.6247eb03a5585p+0, 0x1.6623882552225p+0,
    0x1.6a09e667f3bcdp+0, 0x1.6dfb23c651a2fp+0, 0x1.71f75e8ec5f74p+0, 0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0, 0x1.7e2f336cf4e62p+0, 0x1.82589994cce13p+0, 0x1.868d99b4492edp+0,
    0x1.8ace5422aa0dbp+0, 0x1.8f1ae99157736p+0, 0x1.93737b0cdc5e5p+0, 0x1.97d829fde4e50p+0,
    0x1.9c49182a3f090p+0, 0x1.a0c667b5de565p+0, 0x1.a5503b23e255dp+0, 0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0, 0x1.b33a2b84f15fbp+0, 0x1.b7f76f2fb5e47p+0, 0x1.bcc1e904bc1d2p+0,
    0x1.c199bdd85529cp+0, 0x1.c67f12e57d14bp+0, 0x1.cb720dcef9069p+0, 0x1.d072d4a07897cp+0,
    0x1.d5818dcfba487p+0, 0x1.da9e603db3285p+0, 0x1.dfc97337b9b5fp+0, 0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0, 0x1.efa1bee615a27p+0, 0x1.f50765b6e4540p+0, 0x1.fa7c1819e90d8p+0,
};

}  // namespace detail

/// e^x for every double x, within 1 ulp (tests/unit/test_exp.cpp), without a branch (vector lanes
/// can run it). x = (64·m + j)·ln2/64 + r with |r| ≤ ln2/128 (Cody–Waite: the high part of ln2/64
/// has 32 significant bits, so k·ln2_hi/64 is exact for every k in range); e^r − 1 by its Taylor
/// series to r⁶ (truncation < 1e-19); then 2^(j/64)·(1 + (e^r − 1)) scaled by 2^m in two exact
/// factors 2^⌊m/2⌋·2^(m−⌊m/2⌋), so results down to the subnormals and up to overflow come out
/// right; ±∞ and NaN as std::exp. exp(0) = 1 exactly, so f(0) = 0 in Eq. 1. Every operation is a
/// correctly rounded add or multiply written out, so the result is the same on every IEEE-754
/// machine and in every vector width, provided the compiler does not fuse them (the build sets
/// -ffp-contract=off).
[[gnu::always_inline]] inline double reproducibleExp(double x) {
    constexpr double kSixtyFourOverLn2 = 0x1.71547652b82fep+6;
    constexpr double kLn2HiOver64 = 0x1.62e42fee00000p-7;  // 32 significant bits
    constexpr double kLn2LoOver64 = 0x1.a39ef35793c76p-39;
    constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer held in the low bits
    // Beyond these e^x is ∞ or 0 anyway (e^710 > DBL_MAX, e^−746 < half the least subnormal).
    x = x > 710.0 ? 710.0 : x;
    x = x < -746.0 ? -746.0 : x;
    double kd = x * kSixtyFourOverLn2 + kShift;
    const std::uint64_t kBits = std::bit_cast<std::uint64_t>(kd);  // low 52 bits: 2^51 + k
    kd -= kShift;                                                  // k as a double, exactly
    const double r = (x - kd * kLn2HiOver64) - kd * kLn2LoOver64;
    const double r2 = r * r;
    // e^r − 1 = r + r²·(1/2 + r/6 + r²·(1/24 + r/120 + r²/720))
    const double expm1r = r + r2 * ((0.5 + r * (1.0 / 6.0)) +
                                    r2 * ((1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0)));
    // Exponent-field offsets m1 = ⌊k/128⌋ and m − m1 (m = ⌊k/64⌋) from logical shifts of
    // 2^51 + k: the 2^51 part shifts out above bit 63. j = k mod 64 likewise.
    const std::uint64_t m1Field = (kBits >> 7) << 52;
    const std::uint64_t mField = (kBits >> 6) << 52;
    const double scale = std::bit_cast<double>(
        std::bit_cast<std::uint64_t>(detail::kExp2Table[kBits & 63]) + m1Field);
    const double secondFactor =
        std::bit_cast<double>((std::uint64_t{1023} << 52) + (mField - m1Field));
    return (scale + scale * expm1r) * secondFactor;
}

}  // namespace tabletsim
