// stop_signals.h: preemption. While training runs, SIGINT (Ctrl-C), SIGTERM (kill, scancel,
// docker stop) and SIGUSR1 (Slurm's --signal before a time limit) only record the signal; the loop
// (trainer.cpp) finishes the step in flight, saves a checkpoint and returns 128 + the signal.
#pragma once

namespace qloss {

// While alive, the three signals are recorded rather than acted on (SA_RESETHAND: a second one has
// the default action, the process ends at once; SA_RESTART: a write it lands in goes on). The
// handlers before it are restored at its end. One at a time.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  static int caught();  // the last signal recorded, or 0
};

// "SIGTERM", "SIGUSR1" or "interrupted (SIGINT)", for the line saying how to go on.
const char* signal_name(int signal);

// Whether `code` is run_training's for a stop by a signal (the run can be resumed): 130 Ctrl-C
// (and --stop-after-steps), 143 SIGTERM, 138 SIGUSR1.
bool stopped_by_signal(int code);

}  // namespace qloss
