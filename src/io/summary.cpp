// io/summary.cpp — summary.json's keys from the reports and analyses that hold their values.
#include "io/summary.h"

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

}  // namespace tabletsim
