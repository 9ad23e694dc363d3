// app/progress_line.h — one progress line on stderr: phase, simulated time, steps/s, ETA.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace tabletsim {

/// A progress line redrawn at most once a second (nothing when quiet).
class ProgressLine {
  public:
    explicit ProgressLine(bool quiet);
    /// Ends the line, so that an error printed after the run stops starts a line of its own.
    ~ProgressLine() { done(); }
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;
    /// Called by a phase's step loop: its name, simulated time [s], end time [s], steps so far.
    void operator()(const std::string& phase, double t, double tEnd, std::int64_t steps);
    /// Ends the line (a newline once something was drawn).
    void done();
    /// A one-line message between progress lines.
    void note(const std::string& text);

  private:
    bool mQuiet;
    bool mPrinted = false;
    std::chrono::steady_clock::time_point mStart, mLast{};
};

}  // namespace tabletsim
