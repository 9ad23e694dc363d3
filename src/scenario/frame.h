// scenario/frame.h — what a scenario hands to output sinks: a read-only view of one instant.
#pragma once

#include <string>
#include <vector>

#include "state/contact_network.h"
#include "state/state.h"

namespace tabletsim {

/// One output instant. Sinks only read it; the engine knows no file format.
struct Frame {
    const State& state;
    std::vector<int> coordination;  ///< particle–particle contacts per particle (storage order)
    const std::string& phase;       ///< "fill", "compress", "eject", "relax", "test", "free"
    const std::string& event;       ///< "" for periodic frames, else e.g. "end_of_fill"
    const std::vector<int>* fragment = nullptr;  ///< breaking tests: piece of each particle
    ContactNetwork contacts;  ///< every contact's force at this instant, for sinks that draw it
};

/// Receives frames (VTK writers, trajectory CSV, progress line). Called per frame, never per step.
class FrameSink {
  public:
    virtual ~FrameSink() = default;
    virtual void write(const Frame& frame) = 0;
    virtual void finish() {}
    /// Whether it reads Frame::contacts (the scenario evaluates the network only then).
    virtual bool wantsContacts() const { return false; }
};

/// Whether any of the sinks reads the contact network.
inline bool anyWantsContacts(const std::vector<FrameSink*>& sinks) {
    for (const FrameSink* s : sinks)
        if (s->wantsContacts()) return true;
    return false;
}

}  // namespace tabletsim

namespace tabletsim {

/// Forwards periodic frames at most every `interval` of simulated time, and every event frame.
class IntervalSink : public FrameSink {
  public:
    IntervalSink(FrameSink& target, double interval) : mTarget(target), mInterval(interval) {}
    void write(const Frame& frame) override {
        if (!frame.event.empty()) {
            mTarget.write(frame);
            return;
        }
        const double t = frame.state.time + 1e-9 * mInterval;  // tolerate round-off in the clock
        if (t < mNext) return;
        mTarget.write(frame);
        while (mNext <= t) mNext += mInterval;
    }
    void finish() override { mTarget.finish(); }
    bool wantsContacts() const override { return mTarget.wantsContacts(); }
    /// The next periodic frame's time [s] (a checkpoint keeps it).
    double next() const { return mNext; }
    void setNext(double next) { mNext = next; }

  private:
    FrameSink& mTarget;
    double mInterval;
    double mNext = 0.0;
};

}  // namespace tabletsim
