// Batches of scenario runs: `stride batch` (several scenarios) and `stride sweep`
// (one scenario, many parameter variants) both run scenarios through RunAndScore and
// write one summary table of the runs:
//   <dir>/summary.md    markdown table, one row per run (labels, pass, key metrics)
//   <dir>/summary.json  the same rows, machine-readable
// Each run keeps its own folder with metrics.json, logs and (optionally) video.
// Runs are independent processes on unique shared-memory names, so `jobs` > 1 runs
// them side by side; lock-step results do not depend on `jobs`.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/parser/scenario.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {

struct ScoredRun {
  RunOutcome outcome;
  Metrics metrics;
};

// Runs one scenario and writes its metrics.json (atomically) into the run folder.
ScoredRun RunAndScore(const scenario::Scenario& scenario, const RunOptions& options);

// One run of a batch: the scenario, its options, and labels that name it in the summary
// (e.g. {"scenario", "trot_forward"} or {"pitch_scale", "0.25"}).
struct BatchEntry {
  scenario::Scenario scenario;
  RunOptions options;
  std::vector<std::pair<std::string, std::string>> labels;
};

// Runs every entry, at most `jobs` at a time, and returns the results in entry order.
// `on_done(index, run)` is called (serialised) as each run finishes, for progress output.
// Once an entry's options.stop_signal holds a signal, running runs stop (RunScenario)
// and no further run starts: those are returned as "not run", marked interrupted.
std::vector<ScoredRun> RunBatch(const std::vector<BatchEntry>& entries, int jobs,
                                const std::function<void(size_t, const ScoredRun&)>& on_done);

// summary.md + summary.json in `dir` (written atomically). `title` heads the markdown.
// summary.json says "interrupted" (and the signal) when a run was. With `by_kind`, both
// also give the success rate by terrain kind (scenes::TerrainKind of the scene) and by
// gait (GaitOf), each split by the "perception" label (map / blind) where entries have it:
// summary.json "by_terrain" and "by_gait": [{kind | gait, perception, runs, passed, success_rate}].
void WriteBatchSummary(const std::string& dir, const std::string& title, const std::vector<BatchEntry>& entries,
                       const std::vector<ScoredRun>& runs, bool by_kind = false);

// The gait of a scenario's first walk command ("stand" when it never walks).
std::string GaitOf(const scenario::Scenario& scenario);

}  // namespace stride::runner
