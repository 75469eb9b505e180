#include "tools/runner/suite.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "common/json_file.h"
#include "config/strict_yaml.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

constexpr char kSuiteMarker[] = ".stride-suite";
constexpr double kPi = 3.14159265358979323846;
constexpr double kWalkStart_s = 4.0;    // s, stand-up and a still map before the walk
constexpr double kFirstEdge_m = 1.5;    // m, where the terrain feature starts on the walking line
constexpr double kGoalPastEnd_m = 1.0;  // m, goal x_min beyond the feature's far end
constexpr double kWalkPastEnd_m = 2.0;  // m, the walk command would go this far past it
constexpr double kRamp_s = 1.0;         // s, velocity ramp and gait start
constexpr double kStandAfter_s = 3.0;   // s of standing after the walk

// Integer draws from mt19937 (its output sequence is fixed by the standard; the
// std:: distributions are not, so they are not used).
class Draw {
 public:
  explicit Draw(std::uint32_t seed) : rng_(seed) {}
  // uniform in [lo, hi] (tiny modulo bias: irrelevant for test cases)
  int Int(int lo, int hi) { return lo + static_cast<int>(rng_() % static_cast<std::uint32_t>(hi - lo + 1)); }
  bool Coin() { return Int(0, 1) == 1; }
  std::uint32_t Seed() { return 1 + rng_() % 1000000u; }

 private:
  std::mt19937 rng_;
};

std::string F(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

std::string M(double metres) { return F("%.2f", metres); }

// The scene section, the position of the feature's far end on the walking line [m], and
// a few words for the description.
struct Terrain {
  std::string kind;
  std::string scene;  // YAML lines under `scene:`
  double far_end_m = 0.0;
  std::string words;
};

Terrain DrawStep(Draw& d, bool down) {
  Terrain t;
  const double height = d.Int(5, 22) / 100.0;
  t.kind = down ? "step_down" : "step_up";
  // up: the block beyond the edge is long enough for the walk past it; down: the platform
  // reaches 2.5 m behind the origin (the robot starts on it)
  t.scene = "  type: step\n  step: {height: " + M(height) + ", distance: " + M(kFirstEdge_m) +
            ", width: 4.00, length: " + (down ? "4.00" : "6.00") + (down ? ", direction: down" : "") + "}\n";
  t.far_end_m = kFirstEdge_m;
  t.words = std::string(down ? "step down " : "step up ") + M(height) + " m";
  return t;
}

Terrain DrawSlantedStep(Draw& d) {
  Terrain t;
  const double height = d.Int(5, 22) / 100.0;
  const int angle_deg = d.Int(0, 45);
  const bool down = d.Coin();
  const double angle = angle_deg * kPi / 180.0;
  t.kind = down ? "slanted_step_down" : "slanted_step_up";
  // the edge crosses the walking line at kFirstEdge_m; the feet (|y| <= 0.3 m) cross it up
  // to 0.3 tan(angle) later; wide and long enough for the walk at 45 deg
  t.scene = "  type: slanted_step\n  slanted_step: {height: " + M(height) +
            ", distance: " + F("%.4f", kFirstEdge_m * std::cos(angle)) +
            ", width: 10.00, length: 8.00, angle_deg: " + std::to_string(angle_deg) +
            (down ? ", direction: down" : "") + "}\n";
  t.far_end_m = kFirstEdge_m + 0.3 * std::tan(angle);
  t.words = std::string(down ? "slanted step down " : "slanted step up ") + M(height) + " m at " +
            std::to_string(angle_deg) + " deg";
  return t;
}

Terrain DrawRubble(Draw& d) {
  Terrain t;
  const int per_m2 = d.Int(2, 12);
  const double top = d.Int(3, 10) / 100.0;
  const double x_min = 1.0, x_max = 3.0, y_half = 1.0;
  const int count = per_m2 * static_cast<int>((x_max - x_min) * 2 * y_half);
  t.kind = "rubble";
  t.scene = "  type: rubble\n  rubble: {count: " + std::to_string(count) + ", region: [" + M(x_min) + ", " + M(x_max) +
            ", " + M(-y_half) + ", " + M(y_half) + "], size_range: [0.10, 0.30], height_range: [0.01, " + M(top) +
            "]}\n";
  t.far_end_m = x_max + 0.15;  // box centres up to x_max, half a box beyond
  t.words = "rubble, " + std::to_string(per_m2) + " boxes per m^2 up to " + M(top) + " m";
  return t;
}

Terrain DrawStairs(Draw& d, bool down) {
  Terrain t;
  const int count = d.Int(3, 5);
  const double rise = d.Int(10, 18) / 100.0, run = d.Int(25, 35) / 100.0;
  t.kind = down ? "stairs_down" : "stairs_up";
  t.scene = "  type: stairs\n  stairs: {count: " + std::to_string(count) + ", rise: " + M(rise) + ", run: " + M(run) +
            ", width: 3.00, distance: " + M(kFirstEdge_m) + ", landing: 4.00" + (down ? ", direction: down" : "") +
            "}\n";
  t.far_end_m = kFirstEdge_m + (count - 1) * run;  // the last edge (up: onto the landing)
  t.words = std::string(down ? "stairs down, " : "stairs up, ") + std::to_string(count) + " x " + M(rise) + " / " +
            M(run) + " m";
  return t;
}

SuiteCase DrawCase(Draw& d, std::uint32_t suite_seed, int index, int count) {
  const std::string kind = kSuiteKinds[static_cast<size_t>(index) % kSuiteKinds.size()];
  Terrain t;
  if (kind == "step_up")
    t = DrawStep(d, false);
  else if (kind == "step_down")
    t = DrawStep(d, true);
  else if (kind == "slanted_step")
    t = DrawSlantedStep(d);
  else if (kind == "rubble")
    t = DrawRubble(d);
  else if (kind == "stairs_up")
    t = DrawStairs(d, false);
  else
    t = DrawStairs(d, true);
  SuiteCase c;
  const bool trot = d.Coin();
  c.gait = trot ? "trot" : "static_walk";
  c.speed = (trot ? d.Int(15, 50) : d.Int(15, 20)) / 100.0;  // as the file reads back
  const std::uint32_t seed = d.Seed();
  c.kind = t.kind;
  char name[96];
  std::snprintf(name, sizeof(name), "c%03d_%s_%s", index, t.kind.c_str(), c.gait.c_str());
  c.name = name;
  const double walk_end = std::ceil(2.0 * (kWalkStart_s + (t.far_end_m + kWalkPastEnd_m) / c.speed + kRamp_s)) / 2.0;
  const std::string header = "# stride suite generate --seed " + std::to_string(suite_seed) + " --count " +
                             std::to_string(count) + ": case " + std::to_string(index) +
                             " (generated: regenerate instead of editing)\n";
  c.text = header + "description: >\n  Random terrain case " + std::to_string(index) + " of suite seed " +
           std::to_string(suite_seed) + ": " + t.words + ", " + c.gait + " at " + M(c.speed) + " m/s.\n" +
           "seed: " + std::to_string(seed) + "\n" + "duration_s: " + F("%.1f", walk_end + kStandAfter_s) + "\n" +
           "scene:\n" + t.scene +
           "initial:\n  keyframe: stand\n  position: [0.0, 0.0]\n  yaw_deg: 0.0\n"
           "depth_camera: {model: stereo_noise, width: 424, height: 240, rate_hz: 15}\n"
           "commands:\n  - {t: 0.0, behavior: stand}\n  - {t: " +
           F("%.1f", kWalkStart_s) + ", behavior: walk, gait: " + c.gait + ", velocity: [" + M(c.speed) +
           ", 0.0, 0.0]}\n  - {t: " + F("%.1f", walk_end) + ", behavior: stand}\n" +
           "criteria:\n"
           "  settle_time_s: 3.0\n"
           "  max_tilt_deg: 15.0\n"
           "  min_base_height: 0.35\n"
           "  no_body_contact: true\n"
           "  no_safety_trips: true\n"
           "  max_stance_slip_m: 0.02\n"
           "  hip_foot_distance_m: [0.30, 0.62]\n"
           "  reach: {x_min: " +
           M(t.far_end_m + kGoalPastEnd_m) + ", y_min: -1.0, y_max: 1.0, by_s: " + F("%.1f", walk_end) + "}\n";
  return c;
}

void WriteText(const fs::path& path, const std::string& text) { common::WriteFileAtomically(path.string(), text); }

}  // namespace

Suite GenerateSuite(std::uint32_t seed, int count) {
  if (count < 1 || count > kMaxSuiteCases) {
    throw std::invalid_argument("suite count " + std::to_string(count) + " must be in [1, " +
                                std::to_string(kMaxSuiteCases) + "]");
  }
  Suite suite;
  suite.seed = seed;
  Draw draw(seed);
  suite.batch_text = "# stride suite generate --seed " + std::to_string(seed) + " --count " + std::to_string(count) +
                     " (generated: regenerate instead of editing)\n" + "description: random terrain suite, seed " +
                     std::to_string(seed) + ", " + std::to_string(count) + " cases\nruns:\n";
  for (int i = 0; i < count; ++i) {
    suite.cases.push_back(DrawCase(draw, seed, i, count));
    suite.batch_text += "  - {scenario: cases/" + suite.cases.back().name + ".yaml}\n";
  }
  return suite;
}

std::string WriteSuite(const Suite& suite, const std::string& dir_name) {
  const fs::path dir = fs::absolute(dir_name);
  const bool exists = fs::exists(fs::symlink_status(dir));
  if (exists) {
    if (fs::is_symlink(fs::symlink_status(dir)) || !fs::is_directory(dir)) {
      throw config::ConfigError("--out " + dir_name + ": not a folder");
    }
    const bool marked = fs::is_regular_file(fs::symlink_status(dir / kSuiteMarker));
    if (!marked && !fs::is_empty(dir)) {
      throw config::ConfigError("--out " + dir_name + ": the folder is not empty and holds no " + kSuiteMarker +
                                " marker (not a suite stride wrote): pick another folder or empty it");
    }
    // a suite written before: its cases go, the folder stays
    if (marked) {
      fs::remove_all(dir / "cases");
      fs::remove(dir / "batch.yaml");
    }
  }
  fs::create_directories(dir / "cases");
  WriteText(dir / kSuiteMarker, "stride suite\n");
  for (const auto& c : suite.cases) WriteText(dir / "cases" / (c.name + ".yaml"), c.text);
  const fs::path batch = dir / "batch.yaml";
  WriteText(batch, suite.batch_text);
  return batch.string();
}

}  // namespace stride::runner
