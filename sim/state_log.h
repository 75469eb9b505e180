// The simulator's CSV time series: one row per control period, ground truth and
// what the drives did. Numbers are printed with %.9g, so two bit-identical runs
// give byte-identical files.
#pragma once

#include <cstdio>
#include <string>

#include "hal/robot_types.h"

namespace stride::sim {

struct LogExtras {
  std::uint64_t command_sequence = 0;
  double command_age_s = 0.0;
  int watchdog_joints = 0;
  int body_contact = 0;  // MuJoCo body id of a non-foot robot geom touching the terrain, 0: none
  bool controller_lost = false;
};

class StateLog {
 public:
  explicit StateLog(const std::string& path);  // throws when the file cannot be opened
  ~StateLog();
  void Append(double t, const hal::RobotState& state, const LogExtras& extras);

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace stride::sim
