// engine/kernels/whole_vectors.h — what the kernels' loops share: the whole-vector loop ranges and
// the wall kernel's exp memo. Included by variant.inc only, inside its unnamed namespace.
#pragma once

/// Entries per iteration of the kernels' vector loops: GCC runs them 16 entries at a time with
/// AVX-512 (sixteen 32-bit indices per register, the doubles in two) and 8 with AVX2.
constexpr int kVectorEntries = 16;

/// A range [from, to) of a kernel's entries.
struct EntryRange {
    int from, to;
};

/// The loop ranges covering entries [begin, end) in whole vectors only: [begin, whole) and, for
/// a remainder, the last kVectorEntries entries again. Every kernel loop writes each entry's
/// outputs from inputs the loop does not write, so an entry evaluated twice gets the same bits,
/// and the compiler's scalar remainder loop (a large share of the bonded kernel's time with a few
/// bonds per block) does not run. Fewer than kVectorEntries entries: [begin, end) as it is.
struct WholeVectors {
    EntryRange range[2];
    int count;
    const EntryRange* begin() const { return range; }
    const EntryRange* end() const { return range + count; }
};

inline WholeVectors wholeVectors(int begin, int end) {
    const int n = end - begin;
    if (n < kVectorEntries) return {{{begin, end}, {end, end}}, 1};
    const int whole = begin + n / kVectorEntries * kVectorEntries;
    if (whole == end) return {{{begin, end}, {end, end}}, 1};
    return {{{begin, whole}, {end - kVectorEntries, end}}, 2};
}

/// exp(x) through entry k of the memo: libm's exp when the entry holds another argument (the entry
/// then takes x and exp(x)), the stored value when it holds x; exp's own bits either way.
[[gnu::always_inline]] inline double memoizedExp(double x, const ExpMemo& memo, int k) {
    if (memo.argument == nullptr) return std::exp(x);
    if (!(memo.argument[k] == x)) {
        memo.value[k] = std::exp(x);
        memo.argument[k] = x;
    }
    return memo.value[k];
}
