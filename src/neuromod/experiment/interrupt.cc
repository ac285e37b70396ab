#include "neuromod/experiment/interrupt.h"

#include <atomic>
#include <csignal>

namespace neuromod::experiment {
namespace {

std::atomic<int> stop_signal{-1};  // -1: no stop; 0: programmatic; else the signal number

extern "C" void HandleStop(int signal) {
  int expected = -1;
  if (!stop_signal.compare_exchange_strong(expected, signal)) {
    // Second signal: give up on the clean stop.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

void InstallStopHandlers() {
  static const bool installed = [] {
    std::signal(SIGINT, HandleStop);
    std::signal(SIGTERM, HandleStop);
    return true;
  }();
  (void)installed;
}

bool StopRequested() { return stop_signal.load() >= 0; }
int StopSignal() { return stop_signal.load() > 0 ? stop_signal.load() : 0; }
void RequestStop(int signal) { stop_signal.store(signal); }
void ClearStopRequest() { stop_signal.store(-1); }
int StopExitStatus() { return 128 + (StopSignal() > 0 ? StopSignal() : SIGINT); }

}  // namespace neuromod::experiment
