// app/stop_signal.cpp — the stop request's signal handlers.
#include "app/stop_signal.h"

namespace tabletsim {

volatile std::sig_atomic_t gStopRequested = 0;

namespace {
extern "C" void requestStop(int) {
    gStopRequested = 1;
}
}  // namespace

StopOnSignal::StopOnSignal() {
    gStopRequested = 0;
    std::signal(SIGINT, requestStop);
    std::signal(SIGTERM, requestStop);
}

StopOnSignal::~StopOnSignal() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
}

}  // namespace tabletsim
