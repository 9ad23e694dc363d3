// scenario/rest_clock.h — the rest criterion of the fill and of the ejected tablet: the
// translational kinetic energy per particle below a threshold for a set time (docs/model.md §5).
#pragma once

namespace tabletsim {

/// Counts how long the energy has stayed below the threshold; any step above it restarts the count.
class RestClock {
  public:
    RestClock(double threshold, double duration) : mThreshold(threshold), mDuration(duration) {}
    /// After a step at time t [s] with translational kinetic energy per particle e [J]: true once
    /// e has stayed below the threshold for the duration.
    bool rested(double e, double t) {
        if (!(e < mThreshold)) {
            mCalmSince = -1.0;
            return false;
        }
        if (mCalmSince < 0.0) mCalmSince = t;
        return t - mCalmSince >= mDuration;
    }

  private:
    double mThreshold;         ///< [J]
    double mDuration;          ///< [s]
    double mCalmSince = -1.0;  ///< when the energy last fell below the threshold [s]; −1: above
};

}  // namespace tabletsim
