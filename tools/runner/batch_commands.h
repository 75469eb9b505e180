// The `stride batch` and `stride sweep` subcommands (registered on the stride CLI).
//   stride batch [SCENARIO.yaml...] [--list BATCH.yaml]... [--blind | --with-blind]
//                [--jobs N] [--results DIR] [--name NAME] [--video]
//       runs the scenarios (and the runs of each batch file, batch_file.h), summary in
//       <results>/batch/<name>/summary.{md,json} with the success rate by terrain kind
//       and gait; --blind runs every one blind, --with-blind each with the map and blind
//       (run folders <scenario>/run and <scenario>/blind)
//   stride sweep SWEEP.yaml [--jobs N] [--results DIR] [--name NAME] [--video] [--dry-run]
//       runs the sweep's scenario once per variant (tools/runner/sweep.h), summary in
//       <results>/sweeps/<sweep>/<name>/summary.{md,json} with one column per parameter
// Exit codes as for `stride run`: 0 every run passed, 1 a run failed, 2 bad input
// (every scenario / the sweep and all its variants are checked first; nothing is
// run or written then).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "tools/runner/scenario_runner.h"

namespace stride::runner {

// Adds both subcommands to `app`. After parsing, the returned function runs the one
// that was chosen and returns its exit code, or -1 when neither was chosen.
// `defaults` gives bin_dir and source_dir.
std::function<int()> AddBatchCommands(CLI::App& app, const RunOptions& defaults);

}  // namespace stride::runner
