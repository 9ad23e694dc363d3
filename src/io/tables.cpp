// io/tables.cpp — reference tables of named numeric columns, and broken_bonds.csv.
#include "io/tables.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "io/output_file.h"

namespace tabletsim {

std::vector<TableRow> readNumericTable(const std::string& path) {
    std::vector<TableRow> rows;
    if (path.empty()) return rows;
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the table; check the path");
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        TableRow row;
        size_t k = 0;
        for (std::string cell; std::getline(ss, cell, ',') && k < header.size(); ++k) {
            try {
                row[header[k]] = std::stod(cell);
            } catch (const std::exception&) {
                throw ConfigError(path + ": \"" + cell + "\" in column " + header[k] +
                                  " is not a number");
            }
        }
        if (!row.empty()) rows.push_back(row);
    }
    return rows;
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
