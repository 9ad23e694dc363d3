// app/stop_signal.cpp — the stop request's signal handlers.
#include "app/stop_signal.h"

#include <initializer_list>

namespace tabletsim {

volatile std::sig_atomic_t gStopRequested = 0;

namespace {
extern "C" void requestStop(int) {
    gStopRequested = 1;
}
}  // namespace

StopOnSignal::StopOnSignal() {
    gStopRequested = 0;
    // (SIGHUP: the terminal of an interactive run closed, or a batch system's warning)
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, requestStop);
}

StopOnSignal::~StopOnSignal() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
}

}  // namespace tabletsim
