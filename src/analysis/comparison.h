// analysis/comparison.h — the one rule by which two results agree: per-quantity tolerances (a
// table of name patterns), each quantity's difference measured against its own, the worst listed
// first. `tabletsim compare` and the golden-file tests both judge through it.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace tabletsim {

/// |b − a| ≤ atol + rtol·scale, scale = |a| unless the quantity names another (a curve's largest
/// magnitude); an ignored quantity is listed but never judged.
struct Tolerance {
    double rtol = 0.0;
    double atol = 0.0;
    bool ignore = false;
};

/// Tolerances by quantity name: a default, then patterns with `*` (any run of characters) and
/// `?` (one character); the longest pattern that matches a name decides (an exact name beats
/// any pattern).
class ToleranceTable {
  public:
    explicit ToleranceTable(Tolerance fallback = {}) : mDefault(fallback) {}
    void setDefault(const Tolerance& t) { mDefault = t; }
    void add(std::string pattern, const Tolerance& t) {
        mRules.emplace_back(std::move(pattern), t);
    }
    const Tolerance& of(const std::string& name) const;
    const Tolerance& fallback() const { return mDefault; }

  private:
    Tolerance mDefault;
    std::vector<std::pair<std::string, Tolerance>> mRules;
};

/// Whether name matches pattern (`*`, `?`).
bool matchesPattern(const std::string& pattern, const std::string& name);

/// One quantity of two results compared.
struct Difference {
    std::string quantity;
    double a = 0.0, b = 0.0;  ///< A's and B's values (NaN where one has none)
    double scale = 0.0;       ///< what rtol multiplies: |a|, or the curve's largest magnitude
    Tolerance tolerance;
    std::string note;  ///< where on a curve, or why it cannot be compared ("missing in B")
    /// |b − a| over its allowance atol + rtol·scale: ≤ 1 passes; infinite for a mismatch with no
    /// allowance, a text that differs or a quantity one side lacks.
    double excess() const;
    bool passes() const { return tolerance.ignore || excess() <= 1.0; }
};

/// The comparison of numbers a and b under the table's tolerance for `quantity`.
Difference compareNumbers(const ToleranceTable& table, const std::string& quantity, double a,
                          double b, double scale, std::string note = "");
/// Texts (names, events): equal or not; a difference has no allowance.
Difference compareTexts(const ToleranceTable& table, const std::string& quantity,
                        const std::string& a, const std::string& b);
/// A quantity only one side has (`presentIn` "A" or "B").
Difference missingQuantity(const ToleranceTable& table, const std::string& quantity,
                           const std::string& presentIn);

/// One difference on one line: quantity, A, B, the tolerance and the verdict.
std::string describeDifference(const Difference& d);

/// The differences, the failing ones first by excess, as a fixed-width table of at most `rows`
/// rows, with a closing count line.
std::string differenceTable(std::vector<Difference> differences, int rows);

}  // namespace tabletsim
