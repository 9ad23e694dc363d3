// app/progress_line.cpp — the progress line on stderr.
#include "app/progress_line.h"

#include <cstdio>

namespace tabletsim {

ProgressLine::ProgressLine(bool quiet) : mQuiet(quiet), mStart(std::chrono::steady_clock::now()) {}

void ProgressLine::operator()(const std::string& phase, double t, double tEnd, std::int64_t steps) {
    if (mQuiet) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - mLast < std::chrono::seconds(1)) return;
    mLast = now;
    const double elapsed = std::chrono::duration<double>(now - mStart).count();
    const double rate = elapsed > 0 ? static_cast<double>(steps) / elapsed : 0.0;
    if (phase == "fill") {
        // The fill ends when the bed settles, which cannot be foreseen: no ETA.
        std::fprintf(stderr, "\r%-9s t = %8.5f s (settling; gives up at %.2f s)  %9.0f steps/s   ",
                     phase.c_str(), t, tEnd, rate);
    } else {
        const double eta = t > 0 ? elapsed * (tEnd - t) / t : 0.0;
        std::fprintf(stderr, "\r%-9s t = %8.5f of %.4f s  %9.0f steps/s  ETA %6.0f s   ",
                     phase.c_str(), t, tEnd, rate, eta);
    }
    std::fflush(stderr);
    mPrinted = true;
}

void ProgressLine::done() {
    if (mPrinted && !mQuiet) std::fprintf(stderr, "\n");
    mPrinted = false;
}

void ProgressLine::note(const std::string& text) {
    if (mQuiet) return;
    done();
    std::fprintf(stderr, "%s\n", text.c_str());
}

}  // namespace tabletsim
