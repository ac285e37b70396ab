// Clean stops on Ctrl-C (SIGINT) and SIGTERM: the first signal only sets a flag that running
// experiments poll between iterations/generations; they finish the current one, write its
// checkpoint and return, and `neuromod run` prints where to --resume from and exits 130
// (SIGINT) or 143 (SIGTERM). A second signal ends the process at once.
#ifndef NEUROMOD_EXPERIMENT_INTERRUPT_H_
#define NEUROMOD_EXPERIMENT_INTERRUPT_H_

namespace neuromod::experiment {

// Installs the SIGINT/SIGTERM handlers (idempotent).
void InstallStopHandlers();
// True once a stop was requested (by a signal or RequestStop).
bool StopRequested();
// The signal that requested the stop (0 if none, or if requested programmatically).
int StopSignal();
// For tests and embedders (e.g. the Python bindings): request or clear a stop.
void RequestStop(int signal = 0);
void ClearStopRequest();
// The process exit status for a stop: 128 + signal (130 SIGINT, 143 SIGTERM), 130 otherwise.
int StopExitStatus();

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_INTERRUPT_H_
