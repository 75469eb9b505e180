// A batch file: the list of runs of a `stride batch --list FILE`, e.g. the batch.yaml
// that `stride suite generate` writes beside its cases:
//
//   description: random terrain suite, seed 7, 60 cases     # optional
//   runs:
//     - {scenario: cases/c000_step_up_trot.yaml}
//     - {scenario: ../scenarios/trot_step_up.yaml, blind: true}
//
// `scenario` is a scenario file, relative to the batch file's folder (or absolute);
// `blind` (default false) runs it with stride-controller --blind. Read strictly: an
// unknown, missing or mistyped key is a config::ConfigError naming file:line:col and key.
#pragma once

#include <string>
#include <vector>

namespace stride::runner {

struct BatchFileRun {
  std::string scenario;  // path as resolved against the batch file's folder
  bool blind = false;
};

struct BatchFile {
  std::string file;
  std::string description;
  std::vector<BatchFileRun> runs;  // at least one
};

BatchFile LoadBatchFile(const std::string& path);

}  // namespace stride::runner
