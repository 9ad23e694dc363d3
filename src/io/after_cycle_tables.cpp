// io/after_cycle_tables.cpp — ejection.csv, breaking.csv and breaking_bonds.csv.
#include "io/after_cycle_tables.h"

#include <cstdio>
#include <sstream>

#include "io/output_file.h"

namespace tabletsim {

void writeEjectionTable(const std::string& path, const EjectionReport& report, double forceScale) {
    std::ostringstream o;
    o << "t,lower_punch_z,lower_force,die_axial_force,die_radial_force,lower_force_press_N,"
         "die_axial_force_press_N,bonds,bonds_broken\n";
    char line[320];
    for (const EjectionRow& r : report.rows) {
        std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%lld\n",
                      r.time, r.punchZ, r.punchForce, r.dieAxialForce, r.dieRadialForce,
                      r.punchForce / forceScale, r.dieAxialForce / forceScale, r.bonds,
                      static_cast<long long>(r.bondsBroken));
        o << line;
    }
    writeFileAtomically(path, o.str());
}

void writeBreakingTable(const std::string& path, const std::vector<BreakingTest>& tests,
                        double forceScale) {
    std::ostringstream o;
    o << "orientation_deg,t,platen_travel,platen_force,platen_force_press_N,bonds,bonds_broken\n";
    char line[256];
    for (const BreakingTest& test : tests)
        for (const BreakingRow& r : test.rows) {
            std::snprintf(line, sizeof line, "%.6g,%.10g,%.10g,%.10g,%.10g,%d,%lld\n",
                          test.orientation, r.time, r.travel, r.force, r.force / forceScale,
                          r.bonds, static_cast<long long>(r.bondsBroken));
            o << line;
        }
    writeFileAtomically(path, o.str());
}

void writeTestBrokenBonds(const std::string& path, const std::vector<BreakingTest>& tests) {
    std::ostringstream o;
    o << "orientation_deg,t,id_a,id_b,x,y,z,F_BMax_N\n";
    char line[256];
    for (const BreakingTest& test : tests)
        for (const BrokenBond& b : test.brokenBonds) {
            std::snprintf(line, sizeof line, "%.6g,%.10g,%d,%d,%.10g,%.10g,%.10g,%.10g\n",
                          test.orientation, b.time, b.idA, b.idB, b.position.x(), b.position.y(),
                          b.position.z(), b.breakForce);
            o << line;
        }
    writeFileAtomically(path, o.str());
}

}  // namespace tabletsim
