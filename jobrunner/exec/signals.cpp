#include "exec/signals.hpp"

#include <signal.h>

namespace rodflow::jobrunner {

namespace {
std::atomic<int> g_signal{0};
extern "C" void on_stop_signal(int sig) { g_signal.store(sig); }
}  // namespace

std::atomic<int>& stop_signal() noexcept { return g_signal; }

void catch_stop_signals(std::initializer_list<int> signals) {
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : signals) sigaction(sig, &sa, nullptr);
}

}  // namespace rodflow::jobrunner
