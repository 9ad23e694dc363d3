// io/summary.cpp — summary.json's keys from the reports and analyses that hold their values.
#include "io/summary.h"

#include <algorithm>
#include <cmath>

namespace tabletsim {

nlohmann::json runSummary(const RunConfig& c, int threads) {
    return {{"name", c.name},
            {"seed", c.seed},
            {"threads", threads},
            {"scenario", c.scenario == Scenario::kDie ? "die" : "free"},
            {"unloading", c.unloading == Unloading::kPaper ? "paper" : "plastic"}};
}

nlohmann::json fillSummary(const FillReport& r) {
    return {{"n_particles", r.particles},
            {"particles_generated", r.generated},
            {"particles_scraped", r.removed},
            {"fill_height_m", r.bed.fillHeight},
            {"packing_fraction", r.bed.packingFraction},
            {"core_packing_fraction", r.bed.corePackingFraction},
            {"mean_coordination", r.bed.meanCoordination},
            {"mean_wall_coordination", r.bed.meanWallCoordination},
            {"solid_height_m", r.bed.solidHeight},
            {"sphere_volume_m3", r.bed.sphereVolume},
            {"fill_time_s", r.simulatedTime},
            {"fill_steps", r.steps},
            {"fill_wall_time_s", r.wallTime},
            {"bed_above_table", r.bedAboveTable}};
}

nlohmann::json compressionSummary(const CompressionReport& r, double forceScale) {
    const double toKn = 1.0 / forceScale / 1e3;
    return {{"h_min_m", r.minSeparation},
            {"upper_punch_start_m", r.startZ},
            {"max_upper_force_N", r.maxUpperForce},
            {"max_upper_force_press_kN", r.maxUpperForce * toKn},
            {"max_lower_force_N", r.maxLowerForce},
            {"max_lower_force_press_kN", r.maxLowerForce * toKn},
            {"max_die_radial_force_N", r.maxDieRadialForce},
            {"upper_punch_z_at_max_force_m", r.upperZAtMaxForce},
            {"time_of_max_force_s", r.timeOfMaxForce},
            {"bonds_at_max", r.bondsAtMax},
            {"bonds_final", r.bondsFinal},
            {"bonds_formed", r.bondsFormed},
            {"bonds_reformed", r.bondsReformed},
            {"bonds_broken", r.bondsBroken},
            {"S_t", r.strengthFinal},
            {"S_t_at_max", r.strengthAtMax},
            {"release_time_s", r.releaseTime},
            {"compression_time_s", r.simulatedTime},
            {"compression_steps", r.steps},
            {"compression_wall_time_s", r.wallTime},
            {"compression_dt_min_s", r.minStep},
            {"compression_dt_max_s", r.maxStep}};
}

nlohmann::json compactionAnalysisSummary(const CompactionAnalysis& a) {
    nlohmann::json j;
    j["relative_density_max"] = a.relativeDensityMax;
    j["heckel_yield_pressure_MPa"] = a.heckel.yieldPressure / 1e6;
    j["heckel_intercept"] = a.heckel.line.intercept;
    j["heckel_r2"] = a.heckel.line.r2;
    j["heckel_points"] = a.heckel.line.points;
    j["kawakita_a"] = a.kawakita.a;
    j["kawakita_1_over_b_MPa"] = a.kawakita.oneOverB / 1e6;
    j["kawakita_r2"] = a.kawakita.line.r2;
    j["work_loading_J"] = a.work.loading;
    j["work_unloading_J"] = a.work.unloading;
    j["work_net_J"] = a.work.net;
    j["plasticity"] = a.work.plasticity;
    j["transmission_lower_over_upper"] = a.transmission;
    if (a.released) j["elastic_recovery_in_die"] = a.elasticRecovery;
    j["bond_strength_mean_N"] = a.bondStrengthMean;
    j["bond_strength_sd_N"] = a.bondStrengthSd;
    j["bonds_per_particle"] = a.bondsPerParticle;
    j["reformings_per_bond_formed"] = a.reformingsPerBondFormed;
    if (a.hasBonds) {
        j["first_bonds_mean_r_m"] = a.firstBondsMeanR;
        j["first_bonds_mean_h_m"] = a.firstBondsMeanH;
    }
    return j;
}

nlohmann::json ejectionSummary(const AfterCycleReport& r, const RunConfig& c, double forceScale) {
    const EjectionReport& e = r.ejection;
    const RelaxationReport& x = r.relaxation;
    return {{"ejection_force_max_N", e.maxPunchForce / forceScale},
            {"ejection_force_max_simulated_N", e.maxPunchForce},
            {"ejection_die_friction_max_N", e.maxDieAxialForce / forceScale},
            {"ejection_punch_z_at_max_force_m", e.punchZAtMaxForce},
            {"ejection_stroke_m", e.stroke},
            {"ejection_speed_m_per_s", c.ejection.speed},
            {"ejection_time_s", e.simulatedTime},
            {"ejection_steps", e.steps},
            {"bonds_broken_in_ejection", e.bondsBroken},
            {"particles_fallen_in_ejection", e.particlesFallen},
            {"bonds_broken_in_relaxation", x.bondsBroken},
            {"tablet_thickness_m", x.relaxed.thickness},
            {"tablet_diameter_m", x.relaxed.diameter},
            {"tablet_thickness_end_of_cycle_m", x.endOfCycle.thickness},
            {"axial_recovery_after_ejection", x.axialRecovery},
            {"axial_recovery_from_end_of_cycle", x.axialRecoveryFromCycleEnd},
            {"radial_recovery_after_ejection", x.radialRecovery},
            {"loose_particles", x.looseParticles},
            {"bonds_relaxed", x.bonds},
            {"S_t_relaxed", x.strength},
            {"relaxation_time_s", x.simulatedTime},
            {"relaxed_at_rest", x.atRest},
            {"relaxation_steps", x.steps},
            {"after_cycle_wall_time_s", r.wallTime}};
}

nlohmann::json breakingSummary(const AfterCycleReport& r, double forceScale) {
    const RelaxationReport& x = r.relaxation;
    const double n = static_cast<double>(r.tests.size());
    double sum = 0.0, sum2 = 0.0, bonds = 0.0, fragments = 0.0, broken = 0.0, inertial = 0.0;
    nlohmann::json tests = nlohmann::json::array();
    for (const BreakingTest& t : r.tests) {
        const double force = t.peakForce / forceScale;
        sum += force;
        sum2 += force * force;
        bonds += static_cast<double>(t.bondsBroken);
        fragments += static_cast<double>(t.fragmentMass.size());
        broken += t.broke ? 1.0 : 0.0;
        inertial = std::max(inertial, t.inertialNumber);
        tests.push_back({{"orientation_deg", t.orientation},
                         {"breaking_force_N", force},
                         {"breaking_force_simulated_N", t.peakForce},
                         {"tensile_strength_MPa",
                          tensileStrength(force, x.relaxed.diameter, x.relaxed.thickness) / 1e6},
                         {"platen_travel_at_peak_m", t.travelAtPeak},
                         {"time_of_peak_s", t.timeOfPeak},
                         {"broke", t.broke},
                         {"plane_bond_strength_N", t.planeStrength},
                         {"plane_bonds_broken_at_peak", t.planeBrokenAtPeak},
                         {"plane_bonds_broken", t.planeBroken},
                         {"inertial_number", t.inertialNumber},
                         {"bonds_broken", t.bondsBroken},
                         {"fragments", t.fragmentMass.size()},
                         {"fragment_mass_fractions", t.fragmentMass},
                         {"test_time_s", t.simulatedTime},
                         {"test_steps", t.steps}});
        if (t.broke) tests.back()["time_of_break_s"] = t.timeOfBreak;
    }
    const double mean = sum / n;
    const double sd =
        n > 1.0 ? std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1.0))) : 0.0;
    return {{"breaking_force_N", mean},
            {"breaking_force_sd_N", sd},
            {"tensile_strength_MPa",
             tensileStrength(mean, x.relaxed.diameter, x.relaxed.thickness) / 1e6},
            {"bonds_broken_in_test", bonds / n},
            {"fragments", fragments / n},
            {"tests_broken", broken},
            {"inertial_number_max", inertial},
            {"breaking_tests", tests}};
}

}  // namespace tabletsim
