#include "tools/runner/batch.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "common/json_file.h"
#include "tools/runner/interrupt.h"

namespace stride::runner {
namespace {

std::string Format(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

// What went wrong, for the summary: the process problem, else the failed checks.
std::string FailureText(const ScoredRun& run) {
  if (!run.outcome.problem.empty()) return run.outcome.problem;
  std::string text;
  for (const auto& c : run.metrics.checks) {
    if (c.passed) continue;
    text += (text.empty() ? "" : ", ") + c.name + " " + FormatCheckValue(c, "%.4g") + " (limit " +
            Format("%.4g", c.limit) + ")";
  }
  return text;
}

// The value of an entry's label `key` ("" when it has none).
std::string LabelOf(const BatchEntry& entry, const std::string& key) {
  for (const auto& [k, v] : entry.labels) {
    if (k == key) return v;
  }
  return "";
}

// Success rate of the runs grouped by `group_of(entry)`, one column per perception mode:
// a markdown section and the JSON rows.
void AppendBreakdown(const std::string& title, const std::string& key, const std::vector<BatchEntry>& entries,
                     const std::vector<ScoredRun>& runs, const std::function<std::string(const BatchEntry&)>& group_of,
                     std::string& md, nlohmann::ordered_json& json_rows) {
  struct Count {
    int runs = 0, passed = 0;
  };
  std::vector<std::string> groups, modes;
  std::map<std::pair<std::string, std::string>, Count> counts;
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string group = group_of(entries[i]);
    const std::string label = LabelOf(entries[i], "perception");
    const std::string mode = label.empty() ? "map" : label;
    if (std::find(groups.begin(), groups.end(), group) == groups.end()) groups.push_back(group);
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) modes.push_back(mode);
    Count& c = counts[{group, mode}];
    ++c.runs;
    c.passed += runs[i].metrics.passed ? 1 : 0;
  }
  md += "\n## " + title + "\n\n| " + key + " |";
  std::string rule = "|---|";
  for (const auto& mode : modes) {
    md += " " + mode + " |";
    rule += "---|";
  }
  md += "\n" + rule + "\n";
  for (const auto& group : groups) {
    md += "| " + group + " |";
    for (const auto& mode : modes) {
      const auto it = counts.find({group, mode});
      if (it == counts.end()) {
        md += " - |";
        continue;
      }
      const Count& c = it->second;
      const double rate = static_cast<double>(c.passed) / c.runs;
      md += " " + std::to_string(c.passed) + " of " + std::to_string(c.runs) + " (" + Format("%.0f", 100.0 * rate) +
            " %) |";
      nlohmann::ordered_json row;
      row[key] = group;
      row["perception"] = mode;
      row["runs"] = c.runs;
      row["passed"] = c.passed;
      row["success_rate"] = rate;
      json_rows.push_back(std::move(row));
    }
    md += "\n";
  }
}

}  // namespace

std::string GaitOf(const scenario::Scenario& scenario) {
  for (const auto& c : scenario.commands) {
    if (c.behavior == command::Behavior::kWalk) return c.gait;
  }
  return "stand";
}

ScoredRun RunAndScore(const scenario::Scenario& scenario, const RunOptions& options) {
  ScoredRun run;
  run.outcome = RunScenario(scenario, options);
  run.metrics = ComputeMetrics(scenario, run.outcome);
  common::WriteFileAtomically(run.outcome.run_dir + "/metrics.json",
                              common::DumpJson(MetricsToJson(scenario, run.outcome, run.metrics)));
  return run;
}

std::vector<ScoredRun> RunBatch(const std::vector<BatchEntry>& entries, int jobs,
                                const std::function<void(size_t, const ScoredRun&)>& on_done) {
  std::vector<ScoredRun> runs(entries.size());
  std::atomic<size_t> next{0};
  std::mutex report_mutex;
  auto worker = [&] {
    for (size_t i = next++; i < entries.size(); i = next++) {
      const std::atomic<int>* stop = entries[i].options.stop_signal;
      if (const int signal_number = stop ? stop->load() : 0) {  // SIGINT / SIGTERM: no new runs
        runs[i].outcome.interrupted_by = signal_number;
        runs[i].outcome.problem = "not run: interrupted by " + SignalName(signal_number);
      } else {
        try {
          runs[i] = RunAndScore(entries[i].scenario, entries[i].options);
        } catch (const std::exception& e) {
          runs[i].outcome.problem = std::string("run could not start: ") + e.what();
        }
      }
      const std::lock_guard<std::mutex> lock(report_mutex);
      if (on_done) on_done(i, runs[i]);
    }
  };
  const int n = std::clamp<int>(jobs, 1, std::max<int>(1, static_cast<int>(entries.size())));
  std::vector<std::thread> threads;
  for (int k = 1; k < n; ++k) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return runs;
}

void WriteBatchSummary(const std::string& dir, const std::string& title, const std::vector<BatchEntry>& entries,
                       const std::vector<ScoredRun>& runs, bool by_kind) {
  if (entries.size() != runs.size()) throw std::invalid_argument("WriteBatchSummary: entries and runs differ in size");
  std::filesystem::create_directories(dir);
  std::string md = "# " + title + "\n\n";
  const std::vector<std::string> metric_columns = {
      "result",        "sim s",          "x real time",    "vel RMS [m/s]", "yaw RMS [rad/s]",
      "max slip [cm]", "max tilt [deg]", "min height [m]", "what failed",   "run folder"};
  std::string header = "|", rule = "|";
  if (!entries.empty()) {
    for (const auto& [key, value] : entries.front().labels) {
      header += " " + key + " |";
      rule += "---|";
    }
  }
  for (const auto& c : metric_columns) {
    header += " " + c + " |";
    rule += "---|";
  }
  md += header + "\n" + rule + "\n";
  auto rows = nlohmann::ordered_json::array();
  int passed = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    const auto& m = r.metrics;
    std::string line = "|";
    auto labels = nlohmann::ordered_json::object();
    for (const auto& [key, value] : entries[i].labels) {
      line += " " + value + " |";
      labels[key] = value;
    }
    const std::string folder = std::filesystem::path(r.outcome.run_dir).lexically_relative(dir).string();
    // locomotion columns only where the scenario scores them
    const bool walks = m.velocity_samples > 0, steps = m.stance_phases > 0;
    const std::string failure = FailureText(r);
    line += std::string(" ") + (m.passed ? "PASS" : "**FAIL**") + " | " + Format("%.2f", m.simulated_s) + " | " +
            Format("%.1f", m.real_time_factor) + " | " + (walks ? Format("%.3f", m.velocity_rms) : "-") + " | " +
            (walks ? Format("%.3f", m.yaw_rate_rms) : "-") + " | " +
            (steps ? Format("%.2f", 100.0 * m.max_stance_slip) : "-") + " | " + Format("%.2f", m.max_tilt_deg_settled) +
            " | " + Format("%.3f", m.min_base_height) + " | " + failure + " | " + folder + " |";
    md += line + "\n";
    passed += m.passed ? 1 : 0;
    nlohmann::ordered_json row;
    row["labels"] = labels;
    if (by_kind) {
      row["terrain"] = scenes::TerrainKind(entries[i].scenario.scene);
      row["gait"] = GaitOf(entries[i].scenario);
    }
    row["passed"] = m.passed;
    row["simulated_s"] = m.simulated_s;
    row["real_time_factor"] = m.real_time_factor;
    row["velocity_rms_mps"] = m.velocity_rms;
    row["yaw_rate_rms_radps"] = m.yaw_rate_rms;
    row["max_stance_slip_m"] = m.max_stance_slip;
    row["max_tilt_deg_settled"] = m.max_tilt_deg_settled;
    row["min_base_height_m"] = m.min_base_height;
    row["failure"] = failure;
    row["run_dir"] = folder;
    rows.push_back(std::move(row));
  }
  md += "\n" + std::to_string(passed) + " of " + std::to_string(runs.size()) + " runs passed.\n";
  int interrupted_by = 0;
  for (const auto& r : runs) interrupted_by = interrupted_by ? interrupted_by : r.outcome.interrupted_by;
  if (interrupted_by) md += "\nInterrupted by " + SignalName(interrupted_by) + ": the batch did not finish.\n";
  auto by_terrain = nlohmann::ordered_json::array(), by_gait = nlohmann::ordered_json::array();
  if (by_kind) {
    AppendBreakdown(
        "Success by terrain", "terrain", entries, runs,
        [](const BatchEntry& e) { return scenes::TerrainKind(e.scenario.scene); }, md, by_terrain);
    AppendBreakdown(
        "Success by gait", "gait", entries, runs, [](const BatchEntry& e) { return GaitOf(e.scenario); }, md, by_gait);
  }
  nlohmann::ordered_json summary;
  summary["title"] = title;
  summary["interrupted"] = interrupted_by != 0;
  summary["interrupt_signal"] = interrupted_by ? SignalName(interrupted_by) : "";
  summary["runs"] = runs.size();
  summary["passed"] = passed;
  summary["rows"] = std::move(rows);
  if (by_kind) {
    summary["by_terrain"] = std::move(by_terrain);
    summary["by_gait"] = std::move(by_gait);
  }
  common::WriteFileAtomically(dir + "/summary.md", md);
  common::WriteFileAtomically(dir + "/summary.json", common::DumpJson(summary));
}

}  // namespace stride::runner
