// io/tables.cpp — reference tables of named numeric columns, and broken_bonds.csv.
#include "io/tables.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "io/output_file.h"

namespace tabletsim {

NumericTable readNumericTableWithLines(const std::string& path) {
    NumericTable table;
    if (path.empty()) return table;
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the table; check the path");
    std::string line;
    std::getline(in, line);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::stringstream hs(line);
    for (std::string cell; std::getline(hs, cell, ',');) table.columns.push_back(cell);
    for (int number = 2; std::getline(in, line); ++number) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::stringstream ss(line);
        TableRow row;
        size_t k = 0;
        for (std::string cell; std::getline(ss, cell, ',') && k < table.columns.size(); ++k) {
            try {
                size_t used = 0;
                row[table.columns[k]] = std::stod(cell, &used);
                if (cell.find_first_not_of(" \t", used) != std::string::npos)
                    throw std::invalid_argument(cell);
            } catch (const std::exception&) {
                throw ConfigError(path + ": line " + std::to_string(number) + ": \"" + cell +
                                  "\" in column " + table.columns[k] + " is not a number");
            }
        }
        if (row.empty()) continue;
        table.rows.push_back(std::move(row));
        table.lines.push_back(number);
    }
    return table;
}

std::vector<TableRow> readNumericTable(const std::string& path) {
    return readNumericTableWithLines(path).rows;
}

const TableRow* rowAtThickness(const std::vector<TableRow>& rows, double thicknessMm) {
    for (const TableRow& r : rows)
        if (r.count("thickness_mm") && std::abs(r.at("thickness_mm") - thicknessMm) < 1e-6)
            return &r;
    return nullptr;
}

void writeBrokenBonds(const std::string& path, const std::vector<BrokenBond>& log) {
    std::ostringstream o;
    o << "t,id_a,id_b,x,y,z,F_BMax_N\n";
    char line[256];
    for (const BrokenBond& b : log) {
        std::snprintf(line, sizeof line, "%.10g,%d,%d,%.10g,%.10g,%.10g,%.10g\n", b.time, b.idA,
                      b.idB, b.position.x(), b.position.y(), b.position.z(), b.breakForce);
        o << line;
    }
    writeFileAtomically(path, o.str());
}

}  // namespace tabletsim
