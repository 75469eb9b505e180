// What the controller thought during a run, read back from the run folder's logs
// (README "A run's results"; nothing of the controller's code): per time,
//   footholds: each leg's next planned touch-down of the latest planner cycle
//              (planner_footholds.csv target_x/y/z: foot centre, world, m)
//   support:   the stance feet of the plan's contact phase at that time
//              (planner_support.csv: phase start and duration relative to the cycle)
//   contact:   the contact estimate per leg of the latest tick (controller_ticks.csv)
// Positions are in the controller's world frame: with the ground-truth estimator that
// is the simulator's, with the EKF its own odometry frame (what the controller thinks).
// A log that is missing (a stand has no plan) leaves its part empty. Times are the
// controller's (lock-step: the simulated time). Not real-time code.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace stride::sim {

enum class ContactEstimate { kUnknown, kContact, kNoContact };

struct OverlayState {
  std::array<std::optional<std::array<double, 3>>, 4> foothold;  // LF, RF, LH, RH
  std::array<bool, 4> support_stance{};                          // the phase's stance legs
  std::array<std::array<double, 3>, 4> support_foot{};           // their feet (world, m)
  std::array<ContactEstimate, 4> contact{};
};

class OverlayLog {
 public:
  // Reads the three files of `run_dir` that exist. Throws std::runtime_error naming
  // the file and line for a malformed one.
  static OverlayLog Load(const std::string& run_dir);

  OverlayState At(double t) const;
  bool empty() const { return footholds_.empty() && phases_.empty() && ticks_.empty(); }

 private:
  struct Foothold {
    double t;
    int leg;
    std::array<double, 3> target;
  };
  struct Phase {
    double t, t_start, duration;
    std::array<bool, 4> stance;
    std::array<std::array<double, 3>, 4> foot;
  };
  struct Tick {
    double t;
    std::array<ContactEstimate, 4> contact;
  };
  std::vector<Foothold> footholds_;  // in file order: time ascending
  std::vector<Phase> phases_;
  std::vector<Tick> ticks_;
};

}  // namespace stride::sim
