// engine/team.cpp — block ranges of a team's loops, sized by the threads' measured speeds.
#include "engine/team.h"

#include <algorithm>
#include <cmath>

namespace tabletsim {

void BlockSplit::rebalance(int blocks, int threads) {
    const bool fresh =
        static_cast<int>(bounds.size()) != threads + 1 ||
        static_cast<int>(share.size()) != threads || static_cast<int>(seconds.size()) != threads ||
        std::any_of(seconds.begin(), seconds.end(), [](double t) { return !(t > 0.0); });
    if (fresh) {
        share.assign(threads, 1.0 / threads);
    } else {
        // Blocks per second of each thread (one with no blocks counts as one, so that it keeps a
        // share it can measure), then halfway from the last shares to the rates' shares.
        std::vector<double> rate(threads);
        double sum = 0.0;
        for (int t = 0; t < threads; ++t) {
            rate[t] = std::max(bounds[t + 1] - bounds[t], 1) / seconds[t];
            sum += rate[t];
        }
        for (int t = 0; t < threads; ++t) share[t] = 0.5 * share[t] + 0.5 * rate[t] / sum;
    }
    bounds.assign(threads + 1, 0);
    double cumulative = 0.0;
    for (int t = 0; t + 1 < threads; ++t) {
        cumulative += share[t];
        bounds[t + 1] =
            std::clamp(static_cast<int>(std::lround(cumulative * blocks)), bounds[t], blocks);
    }
    bounds[threads] = blocks;
    seconds.assign(threads, 0.0);
}

BlockRange rangeOfThisThread(const BlockSplit& split, int blocks, int t, int team) {
    const double start = omp_get_wtime();
    if (team == 1) return {0, blocks, start};
    if (static_cast<int>(split.bounds.size()) == team + 1 && split.bounds.back() == blocks)
        return {split.bounds[t], split.bounds[t + 1], start};
    return {static_cast<int>(static_cast<std::int64_t>(blocks) * t / team),
            static_cast<int>(static_cast<std::int64_t>(blocks) * (t + 1) / team), start};
}

bool regionGetsEveryThread(int threads) {
    return !omp_get_dynamic() && omp_get_thread_limit() >= threads &&
           omp_get_active_level() < omp_get_max_active_levels();
}

int TeamGovernor::threadsForStep(int team, const EngineOptions& options) {
    if (team <= 1 || options.teamUse == EngineOptions::TeamUse::kTeam) return team;
    return mSolo ? 1 : team;
}

void TeamGovernor::stepTook(double seconds, bool rebuilt, const EngineOptions& options) {
    // A step that rebuilt the lists is left out: its cost would swamp a short window's timing.
    if (rebuilt) return;
    ++mSteps;
    mSeconds += seconds;
    const int steps = mProbe ? std::max(1, options.teamWindowSteps / 8) : options.teamWindowSteps;
    const double least = mProbe ? options.teamWindowSeconds / 8 : options.teamWindowSeconds;
    if (mSteps >= steps && mSeconds >= least) windowEnded(options);
}

void TeamGovernor::windowEnded(const EngineOptions& options) {
    const double perStep = mSeconds / mSteps;
    mSteps = 0;
    mSeconds = 0.0;
    if (options.teamUse == EngineOptions::TeamUse::kAlternate) {
        mSolo = !mSolo;
        return;
    }
    mSecondsPerStep[mSolo ? 1 : 0] = perStep;
    constexpr double kPreferTeam = 0.95;  // one thread must be 5 % faster to be chosen
    constexpr double kWideMargin = 1.3, kSlowedDown = 1.33;
    constexpr int kFirstSpacing = 4, kMostSpacing = 256;
    if (mProbe) {
        const double team = mSecondsPerStep[0], solo = mSecondsPerStep[1];
        const bool soloFaster = solo < kPreferTeam * team;
        const double margin = soloFaster ? team / solo : solo / team;
        mProbeEvery = soloFaster == mChosenSolo && margin > kWideMargin
                          ? std::min(8 * mProbeEvery, kMostSpacing)
                          : kFirstSpacing;
        mChosenSolo = soloFaster;
        mBaseline = mSecondsPerStep[mChosenSolo ? 1 : 0];
        mProbe = false;
        mWindowsSinceProbe = 0;
    } else {
        if (mBaseline <= 0.0) mBaseline = perStep;
        ++mWindowsSinceProbe;
        const bool slowedDown = perStep > kSlowedDown * mBaseline;
        if (slowedDown) mProbeEvery = kFirstSpacing;
        mProbe = slowedDown || mWindowsSinceProbe >= mProbeEvery;
    }
    mSolo = mProbe ? !mChosenSolo : mChosenSolo;
}

}  // namespace tabletsim
