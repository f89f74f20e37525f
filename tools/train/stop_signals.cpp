// stop_signals.cpp: the handler records the signal; nothing else is safe in a handler.
#include "tools/train/stop_signals.h"

#include <csignal>
#include <iterator>
#include <stdexcept>

#include <signal.h>

namespace qloss {

static volatile std::sig_atomic_t g_stop_signal = 0;
static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGUSR1};
static struct sigaction g_before[std::size(kSignals)];

static void on_stop_signal(int signal) { g_stop_signal = signal; }

static bool g_live = false;  // one at a time: g_before holds the handlers of one

StopSignals::StopSignals() {
  if (g_live) throw std::logic_error("StopSignals: one is already live");
  g_live = true;
  g_stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  sigemptyset(&action.sa_mask);
  for (size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &action, &g_before[i]);
}

StopSignals::~StopSignals() {
  for (size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &g_before[i], nullptr);
  g_live = false;
}

int StopSignals::caught() { return int(g_stop_signal); }

const char* signal_name(int signal) {
  return signal == SIGTERM ? "SIGTERM" : signal == SIGUSR1 ? "SIGUSR1" : "interrupted (SIGINT)";
}

bool stopped_by_signal(int code) { return code == 128 + SIGINT || code == 128 + SIGTERM || code == 128 + SIGUSR1; }

}  // namespace qloss
