#include "tools/runner/interrupt.h"

#include <signal.h>
#include <string>

namespace stride::runner {
namespace {

std::atomic<int> g_interrupt_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free store");

extern "C" void OnInterrupt(int signal_number) {
  int none = 0;
  g_interrupt_signal.compare_exchange_strong(none, signal_number);
}

}  // namespace

const std::atomic<int>& InterruptSignal() { return g_interrupt_signal; }

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::string SignalName(int signal_number) {
  switch (signal_number) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGKILL: return "SIGKILL";
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    default: return "signal " + std::to_string(signal_number);
  }
}

}  // namespace stride::runner
