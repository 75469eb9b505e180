#include "tools/runner/batch_commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/strict_yaml.h"
#include "tools/runner/batch.h"
#include "tools/runner/batch_file.h"
#include "tools/runner/interrupt.h"
#include "tools/runner/progress.h"
#include "tools/runner/report.h"
#include "tools/runner/run_folders.h"
#include "tools/runner/slurm.h"
#include "tools/runner/sweep.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

struct BatchArgs {
  std::vector<std::string> inputs;  // scenarios (batch) or the sweep file (sweep)
  std::vector<std::string> lists;   // batch files (batch --list, batch_file.h)
  bool blind = false;               // batch --blind: every run blind
  bool with_blind = false;          // batch --with-blind: every run also blind
  int jobs = 1;
  std::string name;
  bool video = false;
  bool dry_run = false;
  bool report = false;         // --report: report.html of every run and of the batch / sweep
  bool slurm = false;          // --slurm: one Slurm job array instead of local processes
  SlurmOptions slurm_options;  // --partition, --time, --max-tasks
};

// Local processes (at most --jobs at a time) or one Slurm job array (--slurm).
std::vector<ScoredRun> RunEntries(const BatchArgs& a, const std::vector<BatchEntry>& entries, const std::string& dir,
                                  const std::function<void(size_t, const ScoredRun&)>& on_done) {
  if (a.slurm) return RunBatchOnSlurm(entries, dir, a.slurm_options, on_done);
  return RunBatch(entries, a.jobs, on_done);
}

std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs `stride-controller --check-config` on a configuration; returns its complaint
// ("" when the configuration loads).
std::string CheckControllerConfig(const RunOptions& o, const std::string& config, const std::string& root) {
  const std::string command = Quote(o.bin_dir + "/stride-controller") + " --check-config --config " + Quote(config) +
                              " --root " + Quote(root) + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return "cannot run stride-controller";
  std::string output;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), pipe.get())) output += buf;
  const int status = pclose(pipe.release());
  if (status == 0) return "";
  return output.empty() ? "stride-controller --check-config failed" : output;
}

// Called as each run finishes (serialised by RunBatch): the run's verdict, then runs
// done / total, failures so far and the estimated time left.
class BatchPrinter {
 public:
  explicit BatchPrinter(size_t total) : progress_(total), start_(std::chrono::steady_clock::now()) {}
  void RunDone(const std::string& label, const ScoredRun& r) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    progress_.RunDone(r.metrics.passed, wall);
    std::printf("[%zu] %-40s %s  (%.1fx real time)%s%s\n", progress_.done(), label.c_str(),
                r.metrics.passed ? "PASSED" : "FAILED", r.metrics.real_time_factor,
                r.outcome.problem.empty() ? "" : "  ", r.outcome.problem.c_str());
    std::printf("  progress: %s (%s so far)\n", progress_.Line().c_str(), FormatDuration(wall).c_str());
    std::fflush(stdout);
  }

 private:
  BatchProgress progress_;
  std::chrono::steady_clock::time_point start_;
};

// --report: each run's report.html and the batch's; a failure is printed, the exit code
// of the batch stays that of its runs unless they all passed
int WriteBatchReport(const BatchArgs& a, const std::string& dir) {
  if (!a.report) return 0;
  return WriteReport(dir, /*with_runs=*/true);
}

int StopSignal(const RunOptions& o) { return o.stop_signal ? o.stop_signal->load() : 0; }

int Finish(const std::string& dir, const std::vector<ScoredRun>& runs, const RunOptions& o) {
  size_t passed = 0;
  for (const auto& r : runs) passed += r.metrics.passed ? 1 : 0;
  std::printf("%zu of %zu runs passed; summary: %s/summary.md\n", passed, runs.size(), dir.c_str());
  if (const int signal_number = StopSignal(o)) {
    std::printf("interrupted by %s\n", SignalName(signal_number).c_str());
    return InterruptExitCode(signal_number);
  }
  return passed == runs.size() ? 0 : 1;
}

// The runs a batch command asks for, in order: the scenarios given, then each batch
// file's runs; --blind makes every run blind, --with-blind adds a blind run after each
// run with the map.
std::vector<BatchFileRun> BatchRuns(const BatchArgs& a) {
  std::vector<BatchFileRun> given;
  for (const auto& path : a.inputs) given.push_back({path, false});
  for (const auto& list : a.lists) {
    const BatchFile file = LoadBatchFile(list);  // ConfigError: nothing has run yet
    given.insert(given.end(), file.runs.begin(), file.runs.end());
  }
  if (given.empty()) throw config::ConfigError("stride batch needs scenario files or --list BATCH.yaml");
  std::vector<BatchFileRun> runs;
  for (BatchFileRun run : given) {
    if (a.blind) run.blind = true;
    runs.push_back(run);
    if (a.with_blind && !run.blind) runs.push_back({run.scenario, true});
  }
  return runs;
}

int RunBatchCommand(const BatchArgs& a, const RunOptions& defaults) {
  // everything that names a folder is checked before anything is written
  if (!a.name.empty()) CheckFolderName("--name", a.name);
  const std::vector<BatchFileRun> runs_asked = BatchRuns(a);
  const bool any_blind =
      std::any_of(runs_asked.begin(), runs_asked.end(), [](const BatchFileRun& r) { return r.blind; });
  std::vector<BatchEntry> entries;
  for (const auto& run : runs_asked) {
    BatchEntry e;
    e.scenario = scenario::LoadScenario(run.scenario);  // ConfigError: nothing has run yet
    e.options.blind = run.blind;
    CheckFolderName("scenario file name", e.scenario.name);
    for (const auto& other : entries) {
      if (other.scenario.name == e.scenario.name && other.options.blind == run.blind) {
        throw config::ConfigError(run.scenario + ": a scenario named '" + e.scenario.name + "' (" +
                                  other.scenario.file + ") is already in the batch" + (run.blind ? " blind" : "") +
                                  ": each needs its own run folder");
      }
    }
    e.labels = {{"scenario", e.scenario.name}};
    if (any_blind) e.labels.emplace_back("perception", run.blind ? "blind" : "map");
    entries.push_back(std::move(e));
  }
  const std::string results = fs::absolute(defaults.results_dir).string();
  const std::string dir = (fs::path(results) / "batch" / (a.name.empty() ? RunTimestamp() : a.name)).string();
  CreateRunFolder(results, dir, FolderKind::kBatch);  // replaces only a batch folder the runner made
  for (auto& e : entries) {
    const bool blind = e.options.blind;
    e.options = defaults;
    e.options.results_dir = dir;
    e.options.run_name = blind ? "blind" : "run";
    e.options.blind = blind;
    e.options.video = a.video;
  }
  BatchPrinter printer(entries.size());
  const auto runs = RunEntries(a, entries, dir, [&](size_t i, const ScoredRun& r) {
    printer.RunDone(entries[i].scenario.name + (entries[i].options.blind ? " (blind)" : ""), r);
  });
  WriteBatchSummary(dir, "stride batch (" + std::to_string(entries.size()) + " runs)", entries, runs,
                    /*by_kind=*/true);
  const int report = WriteBatchReport(a, dir);
  const int code = Finish(dir, runs, defaults);
  return code == 0 ? report : code;
}

int RunSweepCommand(const BatchArgs& a, const RunOptions& defaults) {
  if (a.inputs.size() != 1) throw config::ConfigError("stride sweep takes exactly one sweep file");
  if (!a.name.empty()) CheckFolderName("--name", a.name);
  const Sweep sweep = LoadSweep(a.inputs.front(), defaults.source_dir);
  CheckFolderName("sweep file name", sweep.name);
  const std::string scenario_path = fs::path(sweep.scenario).is_absolute()
                                        ? sweep.scenario
                                        : (fs::path(defaults.source_dir) / sweep.scenario).string();
  const scenario::Scenario sc = scenario::LoadScenario(scenario_path);
  CheckFolderName("scenario file name", sc.name);
  const auto variants = ExpandSweep(sweep);
  std::printf("sweep %s: scenario %s, %zu variants\n", sweep.name.c_str(), sc.name.c_str(), variants.size());
  if (a.dry_run) {
    for (const auto& v : variants) {
      std::printf("  %s", v.id.c_str());
      for (const auto& [key, value] : v.labels) std::printf("  %s = %s", key.c_str(), value.c_str());
      std::printf("\n");
    }
    return 0;
  }
  const std::string results = fs::absolute(defaults.results_dir).string();
  const fs::path dir = fs::path(results) / "sweeps" / sweep.name / (a.name.empty() ? RunTimestamp() : a.name);
  const fs::path staging = dir.string() + ".partial";
  // both may be replaced only when the runner made them: checked before either is touched
  CheckReplaceable(results, dir.string(), FolderKind::kSweep);
  CheckReplaceable(results, staging.string(), FolderKind::kSweep);
  CreateRunFolder(results, staging.string(), FolderKind::kSweep);
  fs::create_directories(staging / "variants");
  // every variant's configuration must load before the first run starts
  std::vector<std::string> roots;
  for (const auto& v : variants) {
    roots.push_back(WriteVariantRoot(sweep, v, defaults.source_dir, (staging / "variants").string()));
    const std::string complaint =
        CheckControllerConfig(defaults, roots.back() + "/" + sc.controller_config, roots.back());
    if (const int signal_number = StopSignal(defaults)) {  // the check's child saw the Ctrl-C too
      RemoveRunFolder(results, staging.string(), FolderKind::kSweep);
      std::printf("interrupted by %s before the first run\n", SignalName(signal_number).c_str());
      return InterruptExitCode(signal_number);
    }
    if (!complaint.empty()) {
      RemoveRunFolder(results, staging.string(), FolderKind::kSweep);
      std::string values;
      for (const auto& [key, value] : v.labels) values += " " + key + " = " + value;
      throw config::ConfigError(sweep.file + ": variant" + values +
                                " is not a valid controller configuration: " + complaint);
    }
  }
  fs::copy_file(sweep.file, staging / "sweep.yaml");
  RemoveRunFolder(results, dir.string(), FolderKind::kSweep);
  fs::rename(staging, dir);
  std::vector<BatchEntry> entries;
  for (size_t i = 0; i < variants.size(); ++i) {
    BatchEntry e;
    e.scenario = sc;
    e.options = defaults;
    e.options.results_dir = dir.string();
    e.options.run_name = variants[i].id;
    e.options.video = a.video;
    e.options.source_dir = (dir / "variants" / variants[i].id).string();
    e.labels = {{"variant", variants[i].id}};
    e.labels.insert(e.labels.end(), variants[i].labels.begin(), variants[i].labels.end());
    entries.push_back(std::move(e));
  }
  BatchPrinter printer(entries.size());
  const auto runs = RunEntries(a, entries, dir.string(), [&](size_t i, const ScoredRun& r) {
    std::string label = variants[i].id;
    for (const auto& [key, value] : variants[i].labels) label += " " + key + "=" + value;
    printer.RunDone(label, r);
  });
  WriteBatchSummary(
      dir.string(),
      "stride sweep " + sweep.name + " on " + sc.name + (sweep.description.empty() ? "" : ": " + sweep.description),
      entries, runs);
  const int report = WriteBatchReport(a, dir.string());
  const int code = Finish(dir.string(), runs, defaults);
  return code == 0 ? report : code;
}

}  // namespace

std::function<int()> AddBatchCommands(CLI::App& app, const RunOptions& defaults) {
  auto args = std::make_shared<BatchArgs>();
  auto options = std::make_shared<RunOptions>(defaults);
  auto add_common = [&](CLI::App* cmd) {
    cmd->add_option("--jobs,-j", args->jobs, "runs side by side (each is two processes)")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    cmd->add_option("--results", options->results_dir, "results folder")->capture_default_str();
    cmd->add_option("--name", args->name, "batch folder name (default: a timestamp)");
    cmd->add_flag("--video", args->video, "record a video of every run");
    auto* slurm = cmd->add_flag("--slurm", args->slurm,
                                "run on Slurm: one job array, a task per run (stride run on the shared file system), "
                                "then the same summary and exit code");
    cmd->add_option("--partition", args->slurm_options.partition, "Slurm partition (with --slurm)")->needs(slurm);
    cmd->add_option("--time", args->slurm_options.time_limit, "Slurm time limit per task, e.g. 00:30:00")->needs(slurm);
    cmd->add_option("--max-tasks", args->slurm_options.max_running, "Slurm tasks running at once (0: no limit)")
        ->needs(slurm)
        ->check(CLI::Range(0, 100000));
    cmd->add_flag("--report", args->report,
                  "write report.html for every run and for the batch / sweep (stride report)");
    cmd->add_option("--source", options->source_dir, "stride source folder (models/, config/)")->capture_default_str();
  };
  CLI::App* batch = app.add_subcommand("batch", "run several scenarios headless and tabulate them");
  batch->add_option("scenarios", args->inputs, "scenario YAML files");
  batch->add_option("--list", args->lists,
                    "a batch file (runs: [{scenario: FILE, blind: BOOL}], paths relative to it), e.g. the "
                    "batch.yaml of stride suite generate; may be given more than once");
  auto* blind = batch->add_flag("--blind", args->blind, "run every scenario with stride-controller --blind");
  batch
      ->add_flag("--with-blind", args->with_blind,
                 "run every scenario twice: with the map (run folder 'run') and blind ('blind')")
      ->excludes(blind);
  add_common(batch);
  CLI::App* sweep = app.add_subcommand("sweep", "run one scenario over a grid of controller parameters");
  sweep->add_option("sweep", args->inputs, "sweep YAML (see sweeps/)")->required()->expected(1);
  sweep->add_flag("--dry-run", args->dry_run, "list the variants and stop");
  add_common(sweep);
  return [batch, sweep, args, options]() -> int {
    if (*batch) return RunBatchCommand(*args, *options);
    if (*sweep) return RunSweepCommand(*args, *options);
    return -1;
  };
}

}  // namespace stride::runner
