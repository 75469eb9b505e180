// SIGINT / SIGTERM for the stride CLI. The handlers only record the signal number;
// runs poll it (RunOptions::stop_signal) and stop their processes themselves
// (scenario_runner.h), batches start no further run, and the CLI exits with
// InterruptExitCode (128 + the signal: 130 for SIGINT, 143 for SIGTERM).
#pragma once

#include <atomic>
#include <string>

namespace stride::runner {

// 0 until the first SIGINT or SIGTERM after InstallInterruptHandlers, then its number
// (a later signal does not overwrite it).
const std::atomic<int>& InterruptSignal();

// Installs the handlers for SIGINT and SIGTERM (no SA_RESTART).
void InstallInterruptHandlers();

// "SIGINT", "SIGTERM", "SIGKILL", ..., else "signal N".
std::string SignalName(int signal_number);

inline int InterruptExitCode(int signal_number) { return 128 + signal_number; }

}  // namespace stride::runner
