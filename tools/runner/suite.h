// Randomized terrain suites: `stride suite generate --seed N --count K --out DIR` draws
// K seeded random terrain cases and writes one scenario file per case plus a batch file
// for `stride batch --list DIR/batch.yaml` (batch_file.h):
//
//   DIR/cases/c000_step_up_trot.yaml ...   one scenario per case
//   DIR/batch.yaml                         the runs, in case order
//   DIR/.stride-suite                      marker: DIR may be regenerated
//
// The same seed and count give byte-identical files (mt19937 draws mapped to integers
// by this file, no std:: distributions, fixed number formatting).
//
// A case: the robot stands at the origin facing +x, walks from 4 s with one gait at one
// speed across one terrain feature, and must reach a goal 1 m past the feature's far end
// (within |y| <= 1 m) before the walk command ends; the walk lasts long enough to go 2 m
// past it at the commanded speed (plus 1 s for the ramp), then 3 s of standing. Criteria
// are the terrain scenarios' (no fall, no body contact, slip < 2 cm, hip-foot distance
// in [0.30, 0.62] m, tilt <= 15 deg, no safety trip); the stereo_noise camera is on.
// The terrain kind goes round in case order (kSuiteKinds), the rest is drawn:
//   step up / down      height 5-22 cm, edge 1.5 m ahead
//   slanted step        height 5-22 cm, edge 0-45 deg, up or down; the edge crosses the
//                       walking line 1.5 m ahead
//   rubble              2-12 boxes per m^2 on x in [1, 3] m, |y| <= 1 m, 10-30 cm wide,
//                       1 cm to a top height of 3-10 cm
//   stairs up / down    3-5 steps, rise 10-18 cm, run 25-35 cm, first edge 1.5 m ahead
//   gait                trot at 0.15-0.50 m/s or static_walk at 0.15-0.20 m/s (its
//                       feasible speed: 1.7 s strides of 0.26-0.34 m), each with p = 1/2
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace stride::runner {

inline constexpr std::array<const char*, 6> kSuiteKinds = {"step_up", "step_down", "slanted_step",
                                                           "rubble",  "stairs_up", "stairs_down"};
inline constexpr int kMaxSuiteCases = 10000;

struct SuiteCase {
  std::string name;  // file stem, e.g. "c007_stairs_down_static_walk"
  std::string kind;  // terrain kind as scenes::TerrainKind names it, e.g. "slanted_step_down"
  std::string gait;
  double speed = 0.0;  // m/s
  std::string text;    // the scenario file
};

struct Suite {
  std::uint32_t seed = 0;
  std::vector<SuiteCase> cases;
  std::string batch_text;  // batch.yaml
};

// Draws `count` cases (1..kMaxSuiteCases; std::invalid_argument otherwise).
Suite GenerateSuite(std::uint32_t seed, int count);

// Writes the suite into `dir` (created if needed) and returns the batch file's path.
// `dir` must be missing, empty or a suite folder written before (its marker): then its
// cases/ and batch.yaml are replaced. Anything else is a config::ConfigError, and
// nothing is written or removed.
std::string WriteSuite(const Suite& suite, const std::string& dir);

}  // namespace stride::runner
