// stride: the testbench command line.
//   stride run SCENARIO.yaml [--video] [--report] [--results DIR] [--run NAME] [--command-socket PATH] [--blind]
//              [--hal sim|ethercat [--bus-config FILE]]
//   stride report DIR                           (DIR/report.html of a run, batch or sweep folder)
//   stride video RUN_DIR [--view V] [--no-overlay] (RUN_DIR/video_overlay.mp4: stride-video)
//   stride scene SCENARIO.yaml --out DIR        (write the scene only)
//   stride batch [SCENARIO.yaml...] [--list BATCH.yaml] [--blind | --with-blind] [--jobs N]
//                                               (several runs, one summary table)
//   stride sweep SWEEP.yaml [--jobs N]          (a grid of controller parameters; sweeps/)
//   stride suite generate --seed N --count K --out DIR   (random terrain cases + batch file)
//   stride cmd --socket PATH WORDS...           (one operator command to a running controller)
// `run` exits 0 when every pass criterion holds, 1 when the run failed a
// criterion, 2 for bad input (nothing is written then), 128 + the signal when
// SIGINT (130) or SIGTERM (143) stopped it (metrics.json then says "interrupted").
// `batch` and `sweep` the same. Names (--run, --name) are single folder names
// (tools/runner/run_folders.h).
// `run --report` and `report` exit 2 / 3 when the report could not be written (bad
// input / python3-matplotlib missing), unless the run itself failed (its code wins).
// `cmd` prints the controller's reply and exits 0 on "ok ...", 1 on "error: ...",
// 2 when no controller listens on the socket.
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>

#include "command/command_client.h"
#include "config/strict_yaml.h"
#include "terrain_scenes/scene_generator.h"
#include "tools/runner/batch.h"
#include "tools/runner/batch_commands.h"
#include "tools/runner/interrupt.h"
#include "tools/runner/metrics.h"
#include "tools/runner/progress.h"
#include "tools/runner/report.h"
#include "tools/runner/scenario_runner.h"
#include "tools/runner/suite.h"

namespace {

int GenerateSuite(std::uint32_t seed, int count, const std::string& out) {
  const stride::runner::Suite suite = stride::runner::GenerateSuite(seed, count);
  const std::string batch = stride::runner::WriteSuite(suite, out);
  std::map<std::string, int> kinds;
  for (const auto& c : suite.cases) ++kinds[c.kind];
  std::printf("suite seed %u: %d cases in %s (", seed, count, out.c_str());
  const char* separator = "";
  for (const auto& [kind, n] : kinds) {
    std::printf("%s%s %d", separator, kind.c_str(), n);
    separator = ", ";
  }
  std::printf(")\nrun them: stride batch --list %s [--with-blind] [--jobs N] [--name NAME]\n", batch.c_str());
  return 0;
}

int Run(stride::runner::RunOptions options, bool report) {
  stride::scenario::Scenario scenario;
  try {
    scenario = stride::scenario::LoadScenario(options.scenario_path);
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 2;
  }
  if (!options.command_socket.empty()) {
    if (stride::command::SocketInUse(options.command_socket)) {
      std::fprintf(stderr, "stride: command socket %s is in use: a process listens on it\n",
                   options.command_socket.c_str());
      return 2;
    }
    std::printf("scenario %s: operator commands: stride cmd --socket %s <command> (%s mode)\n", scenario.name.c_str(),
                options.command_socket.c_str(), stride::hal::ToString(scenario.sim.mode));
    std::fflush(stdout);
  }
  stride::runner::RunProgressPrinter progress(stdout, isatty(STDOUT_FILENO) != 0);
  options.on_progress = [&progress](const stride::runner::RunProgress& p) { progress.Update(p); };
  const auto [outcome, metrics] = stride::runner::RunAndScore(scenario, options);
  progress.Finish();
  std::printf("scenario %s%s%s: %s  (%.2f s simulated in %.2f s wall, %.1fx real time)\n", scenario.name.c_str(),
              outcome.blind ? " (blind)" : "", outcome.hal == "ethercat" ? " (EtherCAT)" : "",
              metrics.passed ? "PASSED" : "FAILED", metrics.simulated_s, outcome.wall_time_s, metrics.real_time_factor);
  for (const auto& c : metrics.checks) {
    std::printf("  %-32s %-4s value %s (limit %.6g)\n", c.name.c_str(), c.passed ? "ok" : "FAIL",
                stride::runner::FormatCheckValue(c).c_str(), c.limit);
  }
  if (!outcome.problem.empty()) std::printf("  problem: %s\n", outcome.problem.c_str());
  std::printf("  results: %s\n", outcome.run_dir.c_str());
  if (outcome.interrupted_by) return stride::runner::InterruptExitCode(outcome.interrupted_by);
  const int report_code = report ? stride::runner::WriteReport(outcome.run_dir, false) : 0;
  if (!metrics.passed) return 1;
  return report_code;
}

int Command(const std::string& socket, const std::vector<std::string>& words) {
  std::string line;
  for (const auto& w : words) line += (line.empty() ? "" : " ") + w;
  const auto reply = stride::command::SendCommand(socket, line);
  switch (reply.status) {
    case stride::command::CommandReply::Status::kOk: std::printf("%s\n", reply.text.c_str()); return 0;
    case stride::command::CommandReply::Status::kError: std::printf("%s\n", reply.text.c_str()); return 1;
    case stride::command::CommandReply::Status::kNoController: break;
  }
  std::fprintf(stderr, "stride: %s\n", reply.text.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stride: scenario testbench for the stride locomotion stack"};
  app.require_subcommand(1);
  stride::runner::RunOptions run;
  run.bin_dir = stride::runner::ExecutableDir();
  run.source_dir = STRIDE_SOURCE_DIR;
  run.stop_signal = &stride::runner::InterruptSignal();  // set once the handlers are installed
  auto* run_cmd = app.add_subcommand("run", "run one scenario headless and write its results");
  run_cmd->add_option("scenario", run.scenario_path, "scenario YAML")->required();
  run_cmd->add_flag("--video", run.video, "record video.mp4 (offscreen)");
  bool run_report = false;
  run_cmd->add_flag("--report", run_report, "write report.html into the run folder afterwards (stride report)");
  run_cmd->add_option("--results", run.results_dir, "results folder")->capture_default_str();
  run_cmd->add_option("--run", run.run_name, "run name (default: a timestamp)");
  run_cmd->add_option("--source", run.source_dir, "stride source folder (models/, config/)")->capture_default_str();
  run_cmd->add_option("--command-socket", run.command_socket,
                      "the controller serves operator commands on this Unix socket (stride cmd)");
  run_cmd
      ->add_option("--hal", run.hal,
                   "sim: the HAL over shared memory; ethercat: stride-sim serves the drives and the IMU as "
                   "EtherCAT slaves on a veth pair in a private network namespace, stride-controller's master "
                   "drives them (needs root; the scenario's controller config must use the EKF)")
      ->check(CLI::IsMember({"sim", "ethercat"}))
      ->capture_default_str();
  run_cmd->add_option("--bus-config", run.bus_config,
                      "with --hal ethercat: the bus config of both ends (default config/ethercat/anymal_bus.yaml)");
  run_cmd->add_flag("--blind", run.blind,
                    "stride-controller --blind: walk without the map (same scene, seed and commands; "
                    "run.json and metrics.json say \"blind\": true)");

  std::string report_dir;
  auto* report_cmd = app.add_subcommand(
      "report",
      "write DIR/report.html: plots, metrics and video of a run folder, or the table (and sweep plots) "
      "of a batch or sweep folder with every run's report");
  report_cmd->add_option("dir", report_dir, "run, batch or sweep folder")->required();

  auto* video_cmd = app.add_subcommand(
      "video",
      "film a finished run again with the controller's planned footholds, support polygon and contact "
      "estimate drawn in: RUN_DIR/video_overlay.mp4 (runs stride-video; stride video --help for its options)");
  video_cmd->prefix_command();
  video_cmd->set_help_flag();

  std::string cmd_socket;
  std::vector<std::string> cmd_words;
  auto* cmd_cmd = app.add_subcommand(
      "cmd",
      "send one operator command to a running controller and print its reply "
      "(stand | walk <gait> [vx vy yaw_rate] | velocity <vx> <vy> <yaw_rate> | gait <name> | recover | status | "
      "help)");
  cmd_cmd->add_option("--socket", cmd_socket, "the controller's --command-socket")->required();
  cmd_cmd->add_option("words", cmd_words, "the command, e.g. walk trot 0.3 0 0")->required();
  cmd_cmd->positionals_at_end();

  std::string scene_scenario, scene_out;
  auto* scene_cmd = app.add_subcommand("scene", "write a scenario's terrain scene (MJCF + texture)");
  scene_cmd->add_option("scenario", scene_scenario, "scenario YAML")->required();
  scene_cmd->add_option("--out", scene_out, "output folder")->required();
  const auto run_batch_command = stride::runner::AddBatchCommands(app, run);
  std::uint32_t suite_seed = 1;
  int suite_count = 60;
  std::string suite_out;
  auto* suite_cmd = app.add_subcommand("suite", "randomized terrain suites");
  suite_cmd->require_subcommand(1);
  auto* suite_generate = suite_cmd->add_subcommand(
      "generate",
      "draw seeded random terrain cases: one scenario per case in OUT/cases/ and OUT/batch.yaml "
      "for stride batch --list (the same seed gives the same files)");
  suite_generate->add_option("--seed", suite_seed, "random seed")->required();
  suite_generate->add_option("--count", suite_count, "number of cases")
      ->capture_default_str()
      ->check(CLI::Range(1, stride::runner::kMaxSuiteCases));
  suite_generate->add_option("--out", suite_out, "output folder (missing, empty or a suite written before)")
      ->required();
  CLI11_PARSE(app, argc, argv);

  // run, batch and sweep stop their processes on SIGINT / SIGTERM themselves
  if (*report_cmd) return stride::runner::WriteReport(report_dir, /*with_runs=*/true);
  if (*video_cmd) {
    const std::string video = run.bin_dir + "/stride-video";
    std::vector<std::string> words = video_cmd->remaining();
    std::vector<char*> argv_video = {const_cast<char*>(video.c_str())};
    for (auto& w : words) argv_video.push_back(w.data());
    argv_video.push_back(nullptr);
    execv(video.c_str(), argv_video.data());
    std::fprintf(stderr, "stride: cannot run %s\n", video.c_str());
    return 1;
  }
  if (!*cmd_cmd && !*scene_cmd && !*suite_cmd) stride::runner::InstallInterruptHandlers();
  try {
    if (*run_cmd) return Run(run, run_report);
    if (*suite_cmd) return GenerateSuite(suite_seed, suite_count, suite_out);
    if (const int code = run_batch_command(); code >= 0) return code;
    if (*cmd_cmd) return Command(cmd_socket, cmd_words);
    const auto scenario = stride::scenario::LoadScenario(scene_scenario);
    std::printf("%s\n", stride::scenes::WriteScene(scenario.scene, scene_out,
                                                   run.source_dir + "/" + stride::scenario::SimRobotModel(scenario))
                            .c_str());
    return 0;
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 1;
  }
}
