// io/tables.h — the CSV tables a run reads and writes besides its series: reference tables of named
// numeric columns (the paper's, a press's), and broken_bonds.csv.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "state/bond_store.h"

namespace tabletsim {

/// One row of a table: column name → value.
using TableRow = std::map<std::string, double>;

/// A CSV of named numeric columns with the file's line number of each row.
struct NumericTable {
    std::vector<std::string> columns;
    std::vector<TableRow> rows;  ///< a row without a cell for a column lacks that key
    std::vector<int> lines;      ///< each row's line in the file (the header is line 1)
};

/// A CSV whose header row names numeric columns, row by row (none for an empty path); blank
/// lines are skipped. Throws ConfigError naming the file, the line, the cell and its column.
NumericTable readNumericTableWithLines(const std::string& path);
/// The rows of readNumericTableWithLines.
std::vector<TableRow> readNumericTable(const std::string& path);

/// The row whose thickness_mm is `thicknessMm` (to 1e-6 mm), or null.
const TableRow* rowAtThickness(const std::vector<TableRow>& rows, double thicknessMm);

/// broken_bonds.csv: one row per bond that broke (t, id_a, id_b, x, y, z, F_BMax_N), written
/// atomically.
void writeBrokenBonds(const std::string& path, const std::vector<BrokenBond>& log);

}  // namespace tabletsim
