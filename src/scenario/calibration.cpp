// scenario/calibration.cpp — fit the contact law and the wall friction to a press's records by
// bounded optimization over full simulations of one packing (docs/calibration.md).
#include "scenario/calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "core/errors.h"
#include "scenario/die.h"

namespace tabletsim {

bool CalibrationData::curveHasUnloading() const {
    return std::any_of(curve.begin(), curve.end(),
                       [](const CurvePoint& p) { return p.branch == Branch::kUnloading; });
}

double CalibrationData::minThickness() const {
    double h = std::numeric_limits<double>::infinity();
    for (const PressPoint& p : maxForces) h = std::min(h, p.thickness);
    for (const CurvePoint& p : curve) h = std::min(h, p.position);
    return h;
}

std::string constantName(Constant c) {
    static const char* names[kConstantCount] = {"k", "a", "A", "B", "wall_friction"};
    return names[static_cast<int>(c)];
}

Constant constantNamed(const std::string& name) {
    for (int i = 0; i < kConstantCount; ++i)
        if (constantName(static_cast<Constant>(i)) == name) return static_cast<Constant>(i);
    if (name == "K_b")
        throw ConfigError(
            "calibrate --fit K_b: the bond coefficient is fixed by breaking forces, which "
            "calibrate "
            "does not fit (it fits press curves); leave K_b out of --fit and compare the breaking "
            "tests of [breaking_test] at a few K_b with the measured forces (docs/model.md §13)");
    throw ConfigError("calibrate --fit " + name +
                      ": not a constant calibration fits; expected a comma-separated list of k, "
                      "a, A, B, wall_friction, e.g. --fit k,a,A,B");
}

Constants constantsOf(const RunConfig& config) {
    const MaterialConfig* pellet = config.material("pellet");
    const MaterialConfig* wall = config.material("wall");
    const ContactLaw law = pellet ? pellet->material.law : ContactLaw{};
    return {law.k, law.a, law.A, law.B, wall ? wall->material.friction : Material{}.friction};
}

void applyConstants(RunConfig& config, const Constants& v) {
    for (MaterialConfig& m : config.materials) {
        m.material.law.k = v[0];
        m.material.law.a = v[1];
        m.material.law.A = v[2];
        m.material.law.B = v[3];
        if (m.name == "wall") m.material.friction = v[4];
    }
}

double SearchRange::toUnit(double value) const {
    if (logarithmic) return std::log(value / lower) / std::log(upper / lower);
    return (value - lower) / (upper - lower);
}

double SearchRange::fromUnit(double u) const {
    if (logarithmic) return lower * std::exp(u * std::log(upper / lower));
    return lower + u * (upper - lower);
}

double SearchRange::derivative(double u) const {
    if (logarithmic) return fromUnit(u) * std::log(upper / lower);
    return upper - lower;
}

SearchRange searchRange(Constant c, double start) {
    switch (c) {
        case Constant::kK:
        case Constant::kAmplitude:
            return {start / 30.0, start * 30.0, true};
        case Constant::kRate:
            return {start / 3.0, start * 3.0, true};
        case Constant::kB:
            return {0.02, 0.9, false};
        case Constant::kWallFriction:
            return {0.0, 1.0, false};
    }
    return {};
}

std::string evidenceName(Evidence e) {
    switch (e) {
        case Evidence::kMaxForce:
            return "max_force";
        case Evidence::kLoading:
            return "loading";
        case Evidence::kUnloading:
            return "unloading";
        case Evidence::kForceRatio:
            return "force_ratio";
        case Evidence::kJoint:
            return "joint";
    }
    return "";
}

std::vector<Stage> planStages(const CalibrationData& data, const std::vector<Constant>& fit) {
    auto wanted = [&](Constant c) { return std::find(fit.begin(), fit.end(), c) != fit.end(); };
    std::vector<Stage> stages;
    if (wanted(Constant::kWallFriction)) {
        if (!data.isCurve() || !data.curveHasLower)
            throw ConfigError(
                "calibrate --fit wall_friction: the wall friction is fixed by the lower / upper "
                "punch force ratio; give a --curve CSV with a lower_force_kN column, or leave "
                "wall_friction out of --fit");
        stages.push_back({Evidence::kForceRatio, {Constant::kWallFriction}});
    }
    Stage law{data.isCurve() ? Evidence::kLoading : Evidence::kMaxForce, {}};
    for (Constant c : {Constant::kK, Constant::kRate, Constant::kAmplitude})
        if (wanted(c)) law.constants.push_back(c);
    if (!law.constants.empty()) stages.push_back(law);
    if (wanted(Constant::kB)) {
        if (!data.curveHasUnloading())
            throw ConfigError(
                "calibrate --fit B: B is fixed by the unloading branch; give a --curve CSV whose "
                "punch rises again after its smallest position, or leave B out of --fit");
        stages.push_back({Evidence::kUnloading, {Constant::kB}});
    }
    if (stages.size() > 1) {
        Stage joint{Evidence::kJoint, {}};
        for (const Stage& s : stages)
            joint.constants.insert(joint.constants.end(), s.constants.begin(), s.constants.end());
        stages.push_back(joint);
    }
    if (stages.empty())
        throw ConfigError(
            "calibrate --fit: nothing to fit; name at least one of k, a, A, B, "
            "wall_friction");
    return stages;
}

namespace {

/// Linear interpolation on rows [begin, end) of a branch whose positions are monotone.
double interpolate(const std::vector<double>& z, const std::vector<double>& v, std::size_t begin,
                   std::size_t end, double at) {
    if (begin >= end) return 0.0;
    for (std::size_t k = begin + 1; k < end; ++k) {
        const double lo = std::min(z[k - 1], z[k]), hi = std::max(z[k - 1], z[k]);
        if (at >= lo && at <= hi) {
            const double span = z[k] - z[k - 1];
            const double w = span != 0.0 ? (at - z[k - 1]) / span : 1.0;
            return v[k - 1] + w * (v[k] - v[k - 1]);
        }
    }
    // Outside the rows: the end nearer in position.
    return std::abs(at - z[begin]) <= std::abs(at - z[end - 1]) ? v[begin] : v[end - 1];
}

}  // namespace

double forceAtPosition(const std::vector<double>& z, const std::vector<double>& force, double at) {
    return interpolate(z, force, 0, z.size(), at);
}

double simulatedAt(const SimulatedCurve& sim, const std::vector<double>& values, Branch branch,
                   double at) {
    if (branch == Branch::kLoading) return interpolate(sim.position, values, 0, sim.turn + 1, at);
    return interpolate(sim.position, values, sim.turn, sim.position.size(), at);
}

double recoveredPosition(const SimulatedCurve& sim, double force) {
    for (std::size_t k = sim.turn + 1; k < sim.position.size(); ++k) {
        if (sim.upper[k] <= force) {
            const double span = sim.upper[k - 1] - sim.upper[k];
            const double w = span > 0.0 ? (sim.upper[k - 1] - force) / span : 1.0;
            return sim.position[k - 1] + w * (sim.position[k] - sim.position[k - 1]);
        }
    }
    return sim.position.empty() ? 0.0 : sim.position.back();
}

double logRms(const std::vector<double>& r) {
    if (r.empty()) return 0.0;
    double sq = 0.0;
    for (double x : r) sq += x * x;
    return std::sqrt(sq / static_cast<double>(r.size()));
}

std::vector<double> residuals(const SimulatedCurve& sim, const CalibrationData& data, Evidence e) {
    // A simulated force at or below zero (the punch has not yet touched, or has left the tablet)
    // against a measured one: a large but finite misfit the optimizer can climb out of.
    auto logRatio = [](double simulated, double measured) {
        return std::log(std::max(simulated, 1e-3 * measured) / measured);
    };
    std::vector<double> r;
    if (e == Evidence::kJoint)
        throw std::invalid_argument("residuals: the joint evidence is its stages' kinds together");
    if (e == Evidence::kMaxForce) {
        for (const PressPoint& p : data.maxForces)
            r.push_back(
                logRatio(simulatedAt(sim, sim.upper, Branch::kLoading, p.thickness), p.force));
        return r;
    }
    std::map<int, double> maxUpper, smallest;
    for (const CurvePoint& p : data.curve) {
        maxUpper[p.tablet] = std::max(maxUpper[p.tablet], p.upperForce);
        smallest.try_emplace(p.tablet, p.position);
        smallest[p.tablet] = std::min(smallest[p.tablet], p.position);
    }
    for (const CurvePoint& p : data.curve) {
        const double floor = 0.05 * maxUpper[p.tablet];
        if (p.upperForce < floor) continue;
        if (e == Evidence::kLoading && p.branch == Branch::kLoading) {
            r.push_back(logRatio(simulatedAt(sim, sim.upper, p.branch, p.position), p.upperForce));
        } else if (e == Evidence::kUnloading && p.branch == Branch::kUnloading &&
                   p.upperForce <= 0.8 * maxUpper[p.tablet]) {
            // The unloading branch is nearly vertical in force against position: compared as the
            // recovery (position − h_min) at an equal share of each curve's own max force, it is
            // smooth in B, and independent of how well the loading fit got the max force.
            const double measured = p.position - smallest[p.tablet];
            if (measured <= 0.0) continue;
            const double share = p.upperForce / maxUpper[p.tablet];
            const double simulated = std::max(
                recoveredPosition(sim, share * sim.upper[sim.turn]) - sim.position[sim.turn],
                1e-3 * measured);
            r.push_back(std::log(simulated / measured));
        } else if (e == Evidence::kForceRatio && p.branch == Branch::kLoading &&
                   p.lowerForce >= floor) {
            const double upper = simulatedAt(sim, sim.upper, p.branch, p.position);
            const double lower = simulatedAt(sim, sim.lower, p.branch, p.position);
            r.push_back(logRatio(lower, p.lowerForce) - logRatio(upper, p.upperForce));
        }
    }
    return r;
}

namespace {

bool needsUnloading(const std::vector<Stage>& stages) {
    return std::any_of(stages.begin(), stages.end(),
                       [](const Stage& s) { return s.evidence == Evidence::kUnloading; });
}

/// The fill pressed with `values` to `hMin` (and back when `unload`): the press record.
SimulatedCurve simulate(const RunConfig& base, const State& fill, const Constants& values,
                        double hMin, bool unload) {
    RunConfig c = base;
    applyConstants(c, values);
    c.compression.minSeparation = hMin;
    c.compression.unload = unload;
    // 2500 rows per stroke: the curve is sampled finer than any press records it.
    c.output.seriesInterval = c.compression.halfPeriod / 2500.0;
    DieSimulation sim(c);
    sim.adoptFill(fill);
    const CompressionReport report = sim.compress({});
    SimulatedCurve curve;
    for (const SeriesRow& row : report.series) {
        curve.position.push_back(row.upperPunchZ);
        curve.upper.push_back(row.upperForce / c.output.forceScale);
        curve.lower.push_back(row.lowerForce / c.output.forceScale);
    }
    curve.turn = static_cast<std::size_t>(
        std::min_element(curve.position.begin(), curve.position.end()) - curve.position.begin());
    return curve;
}

std::vector<double> allResiduals(const SimulatedCurve& sim, const CalibrationData& data,
                                 const std::vector<Evidence>& evidence) {
    std::vector<double> all;
    for (Evidence e : evidence) {
        const std::vector<double> r = residuals(sim, data, e);
        all.insert(all.end(), r.begin(), r.end());
    }
    return all;
}

/// Doubles as bytes and back, every bit kept, to cross from the rank that computed them.
std::string toBytes(const std::vector<double>& v) {
    return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double)};
}

std::vector<double> fromBytes(const std::string& bytes) {
    std::vector<double> v(bytes.size() / sizeof(double));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(double));
    return v;
}

std::vector<double> encode(const StartResult& s) {
    std::vector<double> v(s.start.begin(), s.start.end());
    v.insert(v.end(), s.fitted.begin(), s.fitted.end());
    v.push_back(static_cast<double>(s.stages.size()));
    for (const StageResult& st : s.stages) {
        v.push_back(st.evaluations);
        v.push_back(static_cast<double>(st.stop));
        v.push_back(st.objective);
    }
    for (const Trial& t : s.trials) {
        v.push_back(t.stage);
        v.push_back(t.simulations);
        v.insert(v.end(), t.constants.begin(), t.constants.end());
        v.push_back(t.objective);
        v.push_back(t.wallTime);
    }
    return v;
}

StartResult decode(const std::vector<double>& v, const std::vector<Stage>& stages) {
    StartResult s;
    std::size_t k = 0;
    for (double& x : s.start) x = v[k++];
    for (double& x : s.fitted) x = v[k++];
    const auto stageCount = static_cast<std::size_t>(v[k++]);
    for (std::size_t i = 0; i < stageCount; ++i) {
        StageResult st;
        st.stage = stages[i];
        st.evaluations = static_cast<int>(v[k++]);
        st.stop = static_cast<StopReason>(static_cast<int>(v[k++]));
        st.objective = v[k++];
        s.stages.push_back(st);
    }
    while (k < v.size()) {
        Trial t;
        t.stage = static_cast<int>(v[k++]);
        t.simulations = static_cast<int>(v[k++]);
        for (double& x : t.constants) x = v[k++];
        t.objective = v[k++];
        t.wallTime = v[k++];
        s.trials.push_back(t);
    }
    return s;
}

std::vector<double> curveToDoubles(const SimulatedCurve& c) {
    std::vector<double> v{static_cast<double>(c.turn)};
    v.insert(v.end(), c.position.begin(), c.position.end());
    v.insert(v.end(), c.upper.begin(), c.upper.end());
    v.insert(v.end(), c.lower.begin(), c.lower.end());
    return v;
}

SimulatedCurve curveFromDoubles(const std::vector<double>& v) {
    SimulatedCurve c;
    c.turn = static_cast<std::size_t>(v[0]);
    const std::size_t n = (v.size() - 1) / 3;
    c.position.assign(v.begin() + 1, v.begin() + 1 + static_cast<std::ptrdiff_t>(n));
    c.upper.assign(v.begin() + 1 + static_cast<std::ptrdiff_t>(n),
                   v.begin() + 1 + static_cast<std::ptrdiff_t>(2 * n));
    c.lower.assign(v.begin() + 1 + static_cast<std::ptrdiff_t>(2 * n), v.end());
    return c;
}

/// Start j > 0 moves each fitted constant by 0.15 of its range, up or down alternately (by the
/// constant's place and the start's number), so that the starts spread without a random draw.
Constants startPoint(const Constants& base, const std::vector<Constant>& fit, int j) {
    Constants s = base;
    if (j == 0) return s;
    for (std::size_t i = 0; i < fit.size(); ++i) {
        const auto c = static_cast<std::size_t>(fit[i]);
        const SearchRange range = searchRange(fit[i], base[c]);
        const double sign = ((static_cast<int>(i) + j) % 2 == 0) ? 1.0 : -1.0;
        const double u = std::clamp(range.toUnit(base[c]) + sign * 0.15 * ((j + 1) / 2), 0.0, 1.0);
        s[c] = range.fromUnit(u);
    }
    return s;
}

}  // namespace

CalibrationResult calibrate(const RunConfig& base, const State& fill, const CalibrationData& data,
                            const CalibrationSettings& settings, const JobSharing& share,
                            const std::function<void(int, const Trial&)>& onTrial) {
    CalibrationResult result;
    result.stages = planStages(data, settings.fit);
    const bool unload = needsUnloading(result.stages);
    // A curve was checked to reach the config's h_min; a max-force table sets it.
    const double hMin = data.isCurve() ? base.compression.minSeparation : data.minThickness();
    const Constants baseValues = constantsOf(base);
    // The search ranges come from the config's values, the same for every start.
    std::vector<Constant> fitted;
    for (const Stage& s : result.stages)
        for (Constant c : s.constants)
            if (std::find(fitted.begin(), fitted.end(), c) == fitted.end()) fitted.push_back(c);
    result.fittedConstants = fitted;
    std::array<SearchRange, kConstantCount> ranges{};
    for (Constant c : fitted)
        ranges[static_cast<std::size_t>(c)] =
            searchRange(c, baseValues[static_cast<std::size_t>(c)]);
    for (const Stage& s : result.stages)
        if (s.evidence != Evidence::kJoint) result.evidence.push_back(s.evidence);

    std::mutex sayLock;
    auto runStart = [&](std::size_t j) {
        StartResult start;
        start.start = startPoint(baseValues, fitted, static_cast<int>(j));
        Constants current = start.start;
        for (std::size_t si = 0; si < result.stages.size(); ++si) {
            const Stage& stage = result.stages[si];
            // With k and A both free on the loading data, their common magnitude λ is not searched
            // but solved for: quasi-static punch forces scale nearly by λ when k and A do
            // (docs/model.md §7: gravity is < 0.05 % of them), and λ = exp(−mean r) minimises
            // Σ (r + ln λ)². The optimizer then searches the shape (a, A/k) only, k of the stage's
            // start staying the reference the magnitude scales; each trial simulates the
            // reference, solves for λ and simulates the scaled constants.
            const std::vector<Evidence> kinds = stage.evidence == Evidence::kJoint
                                                    ? result.evidence
                                                    : std::vector<Evidence>{stage.evidence};
            auto scales = [](Evidence e) {
                return e == Evidence::kLoading || e == Evidence::kMaxForce;
            };
            const bool magnitudeSolved = std::any_of(kinds.begin(), kinds.end(), scales) &&
                                         std::find(stage.constants.begin(), stage.constants.end(),
                                                   Constant::kK) != stage.constants.end() &&
                                         std::find(stage.constants.begin(), stage.constants.end(),
                                                   Constant::kAmplitude) != stage.constants.end();
            std::vector<Constant> searched;
            for (Constant c : stage.constants)
                if (!(magnitudeSolved && c == Constant::kK)) searched.push_back(c);
            const Constants atStageStart = current;
            auto objective = [&](const std::vector<double>& u) {
                const auto t0 = std::chrono::steady_clock::now();
                Trial trial;
                trial.stage = static_cast<int>(si);
                trial.constants = atStageStart;
                for (std::size_t i = 0; i < u.size(); ++i) {
                    const auto c = static_cast<std::size_t>(searched[i]);
                    trial.constants[c] = ranges[c].fromUnit(u[i]);
                }
                SimulatedCurve sim = simulate(base, fill, trial.constants, hMin, unload);
                if (magnitudeSolved) {
                    // λ from the forces only: the recovery and the force ratio do not scale.
                    double mean = 0.0;
                    std::size_t count = 0;
                    for (Evidence e : kinds)
                        if (scales(e))
                            for (double x : residuals(sim, data, e)) mean += x, ++count;
                    mean /= static_cast<double>(std::max<std::size_t>(count, 1));
                    trial.constants[static_cast<std::size_t>(Constant::kK)] *= std::exp(-mean);
                    trial.constants[static_cast<std::size_t>(Constant::kAmplitude)] *=
                        std::exp(-mean);
                    // The scaling is exact only where every force scales: bonds form above a
                    // fixed F_mb, so the trial is the simulation of the scaled constants.
                    sim = simulate(base, fill, trial.constants, hMin, unload);
                    trial.simulations = 2;
                }
                std::vector<std::vector<double>> parts;
                for (Evidence e : kinds) parts.push_back(residuals(sim, data, e));
                // Each kind of evidence weighs the same, however many points it has: the
                // unloading branch's few points fix B, the loading branch's many the law.
                double squares = 0.0;
                for (const std::vector<double>& part : parts) squares += std::pow(logRms(part), 2);
                trial.objective = std::sqrt(squares / static_cast<double>(parts.size()));
                trial.wallTime =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                start.trials.push_back(trial);
                if (onTrial) {
                    std::lock_guard<std::mutex> guard(sayLock);
                    onTrial(static_cast<int>(j), trial);
                }
                return trial.objective;
            };
            std::vector<double> u0;
            for (Constant c : searched)
                u0.push_back(ranges[static_cast<std::size_t>(c)].toUnit(
                    current[static_cast<std::size_t>(c)]));
            const std::size_t trialsBefore = start.trials.size();
            const MinimizeResult m = minimizeInUnitBox(objective, u0, settings.rules);
            // The stage's result is its best trial (with the magnitude solved for, its constants
            // hold the λ the optimizer's point does not).
            const Trial* bestTrial = &start.trials[trialsBefore];
            for (std::size_t t = trialsBefore; t < start.trials.size(); ++t)
                if (start.trials[t].objective < bestTrial->objective) bestTrial = &start.trials[t];
            current = bestTrial->constants;
            start.stages.push_back({stage, m.evaluations, m.stop, m.value});
        }
        start.fitted = current;
        return toBytes(encode(start));
    };
    const JobResults starts =
        share(static_cast<std::size_t>(std::max(1, settings.starts)), runStart);
    result.ranks = starts.ranks;
    result.simulationsPerRank.assign(static_cast<std::size_t>(starts.ranks), 0);
    for (std::size_t j = 0; j < starts.output.size(); ++j) {
        result.starts.push_back(decode(fromBytes(starts.output[j]), result.stages));
        int n = 0;
        for (const Trial& t : result.starts.back().trials) n += t.simulations;
        result.simulationsPerRank[static_cast<std::size_t>(starts.rank[j])] += n;
        result.simulations += n;
    }
    // The best start: the lowest objective of its last stage, then of the ones before it (ties:
    // the first start).
    auto score = [](const StartResult& s) {
        std::vector<double> v;
        for (auto it = s.stages.rbegin(); it != s.stages.rend(); ++it) v.push_back(it->objective);
        return v;
    };
    for (std::size_t j = 1; j < result.starts.size(); ++j)
        if (score(result.starts[j]) < score(result.starts[static_cast<std::size_t>(result.best)]))
            result.best = static_cast<int>(j);
    result.fitted = result.starts[static_cast<std::size_t>(result.best)].fitted;

    // The fitted point once more (the trials keep their residuals, not their curves), and each
    // fitted constant moved by h of its range: the residuals' Jacobian in the unit box.
    const double h = 0.02;
    std::vector<Constants> points{result.fitted};
    std::vector<double> steps;
    for (Constant c : fitted) {
        const auto ci = static_cast<std::size_t>(c);
        const double u = ranges[ci].toUnit(result.fitted[ci]);
        const double du = u + h <= 1.0 ? h : -h;
        Constants moved = result.fitted;
        moved[ci] = ranges[ci].fromUnit(u + du);
        points.push_back(moved);
        steps.push_back(du);
    }
    const JobResults probes = share(points.size(), [&](std::size_t j) {
        return toBytes(curveToDoubles(simulate(base, fill, points[j], hMin, unload)));
    });
    for (std::size_t j = 0; j < probes.output.size(); ++j)
        ++result.simulationsPerRank[static_cast<std::size_t>(probes.rank[j])];
    result.simulations += static_cast<int>(points.size());
    result.curve = curveFromDoubles(fromBytes(probes.output[0]));
    result.residual = allResiduals(result.curve, data, result.evidence);
    result.residualLogRms = logRms(result.residual);
    for (Evidence e : result.evidence)
        result.evidenceLogRms.push_back(logRms(residuals(result.curve, data, e)));

    const auto n = static_cast<Eigen::Index>(result.residual.size());
    const auto p = static_cast<Eigen::Index>(fitted.size());
    Eigen::MatrixXd jac(n, p);
    for (Eigen::Index i = 0; i < p; ++i) {
        const std::vector<double> moved = allResiduals(
            curveFromDoubles(fromBytes(probes.output[static_cast<std::size_t>(i) + 1])), data,
            result.evidence);
        for (Eigen::Index r = 0; r < n; ++r)
            jac(r, i) = (moved[static_cast<std::size_t>(r)] -
                         result.residual[static_cast<std::size_t>(r)]) /
                        steps[static_cast<std::size_t>(i)];
    }
    // Linearized least squares: cov(u) = σ² (JᵀJ)⁻¹ with σ² = Σ r² / (n − p). The points of one
    // curve are correlated, so this is a lower bound on the uncertainty.
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
    const double largest = eig.eigenvalues().maxCoeff();
    const bool fixed = n > p && largest > 0.0 && eig.eigenvalues().minCoeff() > 1e-10 * largest;
    result.standardError.assign(fitted.size(), std::numeric_limits<double>::quiet_NaN());
    result.correlation.assign(
        fitted.size(),
        std::vector<double>(fitted.size(), std::numeric_limits<double>::quiet_NaN()));
    if (fixed) {
        double sq = 0.0;
        for (double r : result.residual) sq += r * r;
        const double sigma2 = sq / static_cast<double>(n - p);
        const Eigen::MatrixXd cov = sigma2 * jtj.inverse();
        for (Eigen::Index i = 0; i < p; ++i) {
            const auto ci = static_cast<std::size_t>(fitted[static_cast<std::size_t>(i)]);
            const double u = ranges[ci].toUnit(result.fitted[ci]);
            result.standardError[static_cast<std::size_t>(i)] =
                std::abs(ranges[ci].derivative(u)) * std::sqrt(cov(i, i));
            for (Eigen::Index k = 0; k < p; ++k)
                result.correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] =
                    cov(i, k) / std::sqrt(cov(i, i) * cov(k, k));
        }
    }
    return result;
}

}  // namespace tabletsim
