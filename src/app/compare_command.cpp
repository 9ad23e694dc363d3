// app/compare_command.cpp — `tabletsim compare`: two run or series directories, quantity by
// quantity, against per-quantity tolerances; exit 1 when any is outside its own.
#include <cstdio>

#include "app/commands.h"
#include "core/errors.h"
#include "io/run_comparison.h"

namespace tabletsim {

int compareCommand(const CompareCommandOptions& o) {
    Tolerance fallback{o.rtol.value_or(0.0), o.atol.value_or(0.0), false};
    ToleranceTable table = o.tolerancesPath.empty() ? defaultTolerances(fallback)
                                                    : readToleranceFile(o.tolerancesPath, fallback);
    // --rtol/--atol given on the command line override the file's [default].
    Tolerance d = table.fallback();
    if (o.rtol) d.rtol = *o.rtol;
    if (o.atol) d.atol = *o.atol;
    table.setDefault(d);
    CompareOptions options;
    if (o.align == "time")
        options.align = CompareOptions::Align::kTime;
    else if (o.align == "position")
        options.align = CompareOptions::Align::kPosition;
    else
        throw ConfigError("compare: --align " + o.align +
                          ": expected time or position (series.csv matched at equal t, or along "
                          "the loading branch at equal upper_punch_z)");
    const std::vector<Difference> differences = compareResults(o.dirA, o.dirB, table, options);
    std::printf("A: %s\nB: %s\n%s", o.dirA.c_str(), o.dirB.c_str(),
                differenceTable(differences, o.rows).c_str());
    for (const Difference& diff : differences)
        if (!diff.passes()) return kExitDifferent;
    return kExitOk;
}

}  // namespace tabletsim
