// Terrain perception end to end: stride-sim renders the front depth camera, the HAL
// carries the frames, stride-controller fuses and processes the elevation map, and
// the map it writes (map.csv) is checked against the scene's true geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

constexpr double kEdgeX = 1.45;   // m, the step edge in perception_step.yaml
constexpr double kHeight = 0.15;  // m
constexpr double kCell = 0.02;    // m, map resolution

struct MapCell {
  double x, y, elevation, normal_z, score;
  bool observed, safe;
  bool interior = false;  // every cell of its normal-estimation patch (6 cm) is observed
};

long long Key(double x, double y) {
  return (std::llround(x / kCell - 0.5) + 100000) * 1000000LL + std::llround(y / kCell - 0.5) + 100000;
}

void MarkInterior(std::vector<MapCell>& cells) {
  std::set<long long> observed;
  for (const auto& c : cells)
    if (c.observed) observed.insert(Key(c.x, c.y));
  for (auto& c : cells) {
    c.interior = c.observed;
    for (int dx = -3; dx <= 3 && c.interior; ++dx)
      for (int dy = -3; dy <= 3 && c.interior; ++dy)
        if (dx * dx + dy * dy <= 9) c.interior = observed.count(Key(c.x + dx * kCell, c.y + dy * kCell)) > 0;
  }
}

std::vector<MapCell> ReadMap(const std::string& path) {
  const Series s = ReadCsv(path);
  const int x = s.Column("x"), y = s.Column("y"), o = s.Column("observed"), e = s.Column("elevation"),
            n = s.Column("normal_z"), sc = s.Column("score"), b = s.Column("binary");
  std::vector<MapCell> cells;
  for (const auto& r : s.rows) cells.push_back({r[x], r[y], r[e], r[n], r[sc], r[o] > 0.5, r[b] > 0.5});
  MarkInterior(cells);
  return cells;
}

// perception_step.yaml with the depth model and extra YAML replaced/appended
std::vector<MapCell> RunPerception(const std::string& model, double duration_s, const std::string& extra,
                                   const std::string& scene_override = "",
                                   const std::vector<std::pair<std::string, std::string>>& replacements = {}) {
  const std::string dir = testing::ScratchDir();
  std::ifstream in(testing::SourcePath("scenarios/perception_step.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  auto replace = [&yaml](const std::string& from, const std::string& to) {
    const auto at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  };
  replace("model: stereo_noise", "model: " + model);
  replace("duration_s: 4.0", "duration_s: " + std::to_string(duration_s));
  for (const auto& [from, to] : replacements) replace(from, to);
  if (!scene_override.empty()) {
    const auto a = yaml.find("scene:"), b = yaml.find("initial:");
    yaml.replace(a, b - a, scene_override);
  }
  const std::string path = dir + "/perception_" + model + ".yaml";
  std::ofstream(path) << yaml << extra;
  const auto sc = scenario::LoadScenario(path);
  const auto outcome = RunScenario(sc, testing::BuildRunOptions(dir + "/results"));
  EXPECT_TRUE(outcome.problem.empty()) << outcome.problem;
  nlohmann::json summary = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_GE(summary["depth_frames_fused"].get<int>(), static_cast<int>(duration_s * 15) - 2);
  EXPECT_EQ(summary["depth_frames_dropped"].get<int>(), 0);
  EXPECT_EQ(summary["depth_frames_late"].get<int>(), 0);  // lock-step: frames precede their state
  for (const char* png : {"map_elevation.png", "map_normal_z.png", "map_score.png", "map_binary_score.png"}) {
    EXPECT_TRUE(std::filesystem::exists(outcome.run_dir + "/" + png)) << png;
  }
  return ReadMap(outcome.run_dir + "/map.csv");
}

double TrueStepHeight(double x) { return x >= kEdgeX ? kHeight : 0.0; }

struct StepReport {
  double rms = 0;
  int observed = 0;
  int near_edge = 0, near_edge_unsafe = 0;
  int far_flat = 0, far_flat_safe = 0;
  double worst_flat_normal_deg = 0;
};

StepReport Evaluate(const std::vector<MapCell>& cells) {
  StepReport r;
  double sum = 0;
  for (const auto& c : cells) {
    const double d_edge = std::abs(c.x - kEdgeX);
    if (d_edge <= 0.03) {
      ++r.near_edge;
      r.near_edge_unsafe += !c.safe;
    }
    if (!c.observed) continue;
    // cells whose footprint straddles the edge have no single true height
    if (d_edge > kCell) {
      sum += std::pow(c.elevation - TrueStepHeight(c.x), 2);
      ++r.observed;
    }
    // flat, farther than 10 cm from any edge (the step's front edge; its sides lie
    // at the map border, and the map border itself has half a patch of support)
    if (d_edge > 0.10 && std::abs(c.y) < 1.3) {
      ++r.far_flat;
      r.far_flat_safe += c.safe;
      if (c.interior) {
        r.worst_flat_normal_deg =
            std::max(r.worst_flat_normal_deg, std::acos(std::min(1.0, c.normal_z)) * 180.0 / M_PI);
      }
    }
  }
  r.rms = r.observed ? std::sqrt(sum / r.observed) : 1e9;
  std::printf(
      "[ metrics  ] observed %d rms %.4f m, edge cells %d unsafe %d, far flat %d safe %d, "
      "worst flat normal %.2f deg\n",
      r.observed, r.rms, r.near_edge, r.near_edge_unsafe, r.far_flat, r.far_flat_safe, r.worst_flat_normal_deg);
  return r;
}

TEST(PerceptionScenario, IdealDepthMapsTheStepWithinOneCentimetre) {
  const StepReport r = Evaluate(RunPerception("ideal", 1.5, ""));
  EXPECT_GT(r.observed, 3000);
  EXPECT_LT(r.rms, 0.01);
  EXPECT_GT(r.near_edge, 50);
  EXPECT_EQ(r.near_edge_unsafe, r.near_edge) << "every cell within 3 cm of the edge is unsafe";
  EXPECT_GE(r.far_flat_safe, 0.99 * r.far_flat);
  EXPECT_LT(r.worst_flat_normal_deg, 3.0);
}

TEST(PerceptionScenario, StereoNoiseDepthMapsTheStepWithin2p5Centimetres) {
  const StepReport r = Evaluate(RunPerception("stereo_noise", 2.0, ""));
  EXPECT_GT(r.observed, 3000);
  EXPECT_LT(r.rms, 0.025);
  EXPECT_EQ(r.near_edge_unsafe, r.near_edge);
  EXPECT_GE(r.far_flat_safe, 0.99 * r.far_flat);
  EXPECT_LT(r.worst_flat_normal_deg, 3.0);
}

TEST(PerceptionScenario, SgbmStereoMatchingMapsTheStepWithin3Centimetres) {
  // real stereo matching of the rendered, textured left and right images: no issue
  // bound exists for it; 3 cm keeps it in the class of the stereo noise model
  const StepReport r = Evaluate(RunPerception("sgbm", 1.0, ""));
  EXPECT_GT(r.observed, 2500);
  EXPECT_LT(r.rms, 0.03);
  EXPECT_EQ(r.near_edge_unsafe, r.near_edge);
}

TEST(PerceptionScenario, NormalsOnA15DegreeInclineWithin3Degrees) {
  // a block whose top rises at 15 deg away from a low edge 1.0 m ahead
  const std::string scene =
      "scene:\n  type: slanted_step\n  slanted_step: {height: 0.02, distance: 1.0, width: 3.0, "
      "length: 2.0, angle_deg: 0.0, incline_deg: 15.0}\n";
  const auto cells = RunPerception("stereo_noise", 1.5, "", scene);
  int on_incline = 0;
  double worst = 0;
  for (const auto& c : cells) {
    if (!c.interior || c.x < 1.15 || std::abs(c.y) > 1.3 || c.x > 2.1) continue;
    ++on_incline;
    worst = std::max(worst, std::abs(std::acos(std::min(1.0, c.normal_z)) * 180.0 / M_PI - 15.0));
  }
  std::printf("[ metrics  ] incline cells %d, worst normal error %.2f deg\n", on_incline, worst);
  EXPECT_GT(on_incline, 1000);
  EXPECT_LT(worst, 3.0);
}

TEST(PerceptionScenario, CellsSeenBeforeTheRobotMovedKeepTheirWorldHeights) {
  // start 0.5 m further back, then move 0.5 m forward kinematically (the map window
  // slides with the robot as a circular buffer). The base is carried, its feet slide:
  // no leg odometry can follow, so the map is fused on the ground truth (the external
  // localisation config) to test the buffer alone
  const auto cells = RunPerception("ideal", 2.2,
                                   "sim:\n  kinematic_base: {start_s: 0.6, duration_s: 1.0, velocity: [0.5, 0.0]}\n"
                                   "controller_config: config/controller/ground_truth.yaml\n",
                                   "", {{"position: [0.0, 0.0]", "position: [-0.5, 0.0]"}});
  // after the move the camera's footprint starts about 1.3 m ahead: the ground below
  // x = 1.2 was seen only before the move
  int seen_before = 0;
  double sum = 0;
  for (const auto& c : cells) {
    if (!c.observed || c.x > 1.2) continue;
    ++seen_before;
    sum += c.elevation * c.elevation;
  }
  const double rms_before = seen_before ? std::sqrt(sum / seen_before) : 1e9;
  std::printf("[ metrics  ] cells seen only before the move %d, rms %.4f m\n", seen_before, rms_before);
  EXPECT_GT(seen_before, 1000);
  EXPECT_LT(rms_before, 0.01);
  const StepReport r = Evaluate(cells);
  EXPECT_LT(r.rms, 0.01);
}

// With depth_camera.latency_s stride-sim renders each frame in a second thread while the
// physics goes on and delivers it a fixed number of periods after its exposure: lock-step
// runs of a trot up a step (the map steers the footholds) stay bit for bit the same, and
// every frame reaches the controller 16 periods (40 ms) after its stamp.
TEST(PerceptionScenario, CameraLatencyRunsAreBitIdenticalAndFramesArriveLate) {
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(
      dir, "scenarios/trot_step_up.yaml", "trot_step_up_latency",
      {{"duration_s: 20.0", "duration_s: 7.0"},
       {"rate_hz: 15", "rate_hz: 15\n  latency_s: 0.04"},
       {"{t: 17.0, behavior: stand}", "{t: 6.5, behavior: stand}"},
       {"x_min: 2.6, y_min: -1.0, y_max: 1.0, by_s: 17.0", "x_min: 0.4, y_min: -1.0, y_max: 1.0, by_s: 7.0"}}));
  ASSERT_TRUE(sc.depth_camera.has_value());
  ASSERT_EQ(sc.depth_camera->latency_s, 0.04);
  const auto a = testing::ExpectBitIdenticalRuns(sc, dir + "/results");
  ASSERT_TRUE(a.problem.empty()) << a.problem;
  const std::string b_dir = a.run_dir.substr(0, a.run_dir.size() - 1) + "b";
  EXPECT_EQ(testing::ReadFile(a.run_dir + "/map.csv"), testing::ReadFile(b_dir + "/map.csv"));
  nlohmann::json c = common::ReadJsonFile(a.run_dir + "/controller_summary.json");
  const int fused = c["depth_frames_fused"].get<int>();
  EXPECT_GE(fused, 7 * 15 - 2);
  EXPECT_EQ(c["depth_frames_late"].get<int>(), fused);  // older than two periods on arrival
  EXPECT_EQ(c["depth_frames_without_estimate"].get<int>(), 0);
  EXPECT_TRUE(c["locomotion_started"].get<bool>());
  nlohmann::json s = common::ReadJsonFile(a.run_dir + "/sim_summary.json");
  EXPECT_EQ(s["depth_frames"].get<int>(), fused);
}

}  // namespace
}  // namespace stride::runner
