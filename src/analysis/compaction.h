// analysis/compaction.h — what pharmaceutical scientists read off a press: relative density with
// the overlap correction, Heckel, Kawakita, work of compaction, elastic recovery, transmission.
#pragma once

#include <vector>

#include "state/state.h"

namespace tabletsim {

/// Volume of the lens where two spheres of radii r1, r2 at centre distance d overlap [m³]; 0 when
/// they do not touch, the smaller sphere's volume when one contains the other.
double lensVolume(double r1, double r2, double d);

/// Volume of the cap of a sphere of radius r that lies beyond a plane it penetrates by depth h
/// [m³] (0 ≤ h ≤ 2r).
double capVolume(double r, double h);

/// Solid volume inside the die: Σ sphere volumes − Σ lens volumes of overlapping pairs − the
/// caps beyond the punches and the die wall (the wall's cap taken as a plane's) [m³]. Counts
/// each overlap once; triple overlaps are rare and small, so the result is ≤ the union of the
/// spheres to within their volume.
double solidVolumeInDie(const State& state, double dieRadius, double floorZ, double topZ);

/// One point of a compaction curve, in press-equivalent units.
struct CompactionPoint {
    double punchPosition = 0.0;    ///< upper punch above the lower punch [m]
    double pressure = 0.0;         ///< upper punch force / die area, press-equivalent [Pa]
    double relativeDensity = 0.0;  ///< solid volume / (die area × punch separation) [-]
};

/// A straight line y = slope·x + intercept fitted by least squares, with its R².
struct LineFit {
    double slope = 0.0, intercept = 0.0, r2 = 0.0;
    int points = 0;
};
LineFit fitLine(const std::vector<double>& x, const std::vector<double>& y);

/// Which part of the loading curve the Heckel and Kawakita fits use [choice]: pressures between
/// these fractions of the maximum pressure — above the rearrangement at the start, below the
/// end where the density saturates.
struct FitWindow {
    double lowFraction = 0.3, highFraction = 0.9;
};

/// Heckel: ln(1/(1 − D)) = K·P + A on the loading branch; yield pressure P_y = 1/K [Pa].
struct HeckelResult {
    LineFit line;
    double yieldPressure = 0.0;  ///< [Pa]
};
HeckelResult heckel(const std::vector<CompactionPoint>& loading, const FitWindow& window = {});

/// Kawakita: C = (V0 − V)/V0 = a·b·P/(1 + b·P), fitted as P/C = P/a + 1/(a·b) on the loading
/// branch; V ∝ punch separation, V0 at the first point.
struct KawakitaResult {
    LineFit line;
    double a = 0.0;         ///< limiting volume reduction [-]
    double oneOverB = 0.0;  ///< pressure at half of a [Pa]
};
KawakitaResult kawakita(const std::vector<CompactionPoint>& loading, const FitWindow& window = {});

/// Works of one force–displacement cycle of the upper punch (press-equivalent) [J]: loading
/// ∫F dz while the punch descends, elastic (unloading) ∫F dz while it rises, net = their
/// difference; plasticity = net / loading (trapezoidal rule on the recorded points).
struct CompactionWork {
    double loading = 0.0, unloading = 0.0, net = 0.0, plasticity = 0.0;
};
CompactionWork compactionWork(const std::vector<double>& punchPosition,
                              const std::vector<double>& force);

/// A compaction cycle as its record gives it: the upper punch at each recorded instant
/// (press-equivalent forces) and the cycle's landmarks.
struct CompactionRecord {
    std::vector<double> time;             ///< [s]
    std::vector<double> punchPosition;    ///< upper punch above the lower punch [m]
    std::vector<double> force;            ///< upper punch force, press-equivalent [N]
    std::vector<double> relativeDensity;  ///< [-]
    double timeOfMaxForce = 0.0;          ///< [s]
    double releaseTime = -1.0;   ///< when the upper punch lost the tablet [s]; −1: it did not
    double minSeparation = 0.0;  ///< h_min [m]
    double maxUpperForce = 0.0;  ///< [N] (any scale: only ratios are taken)
    double maxLowerForce = 0.0;  ///< [N], the same scale
    double dieRadius = 0.0;      ///< [m]
};

/// What a pharmaceutical scientist reads off a cycle and its tablet (docs/model.md §9; the
/// summary.json keys in docs/outputs.md).
struct CompactionAnalysis {
    double relativeDensityMax = 0.0;  ///< [-]
    HeckelResult heckel;              ///< on the loading branch, pressure press-equivalent
    KawakitaResult kawakita;
    CompactionWork work;           ///< press-equivalent [J]
    double transmission = 0.0;     ///< max lower / max upper punch force [-]
    bool released = false;         ///< the upper punch let go of the tablet
    double elasticRecovery = 0.0;  ///< in the die: (z at release − h_min) / h_min [-]
    double bondStrengthMean = 0.0, bondStrengthSd = 0.0;  ///< over live bonds [N]
    double bondsPerParticle = 0.0;                        ///< 2 × bonds / particles [-]
    double reformingsPerBondFormed = 0.0;                 ///< [-]
    bool hasBonds = false;
    /// Where bonding began: the mean r and h of the first-formed 10 % of live bonds, at their
    /// current midpoints [m].
    double firstBondsMeanR = 0.0, firstBondsMeanH = 0.0;
};

/// The analyses of a cycle's record and of the tablet it left (its live bonds).
CompactionAnalysis analyzeCompaction(const CompactionRecord& record, const State& tablet);

}  // namespace tabletsim
