// What the walking controller logs for the thesis plots (Fig 6.3, Fig 6.5-6.7), written as
// CSV files into the run folder at the end (README "A run's results" lists the columns).
//   planner_footholds.csv  per planner cycle and leg with a coming touch-down: the LIP
//                          foothold P_r_Des (eq 3.3), the corrected P_r_Corr (eq 3.5/eq 3.6),
//                          the QP result (eq 3.7), the final target on the map, the
//                          correction (none / gaussian / step_over) and its edge, how the
//                          target met the terrain, the swing's highest terrain
//   planner_plan.csv       per planner cycle: the plan sampled over its horizon (CoM,
//                          ZMP of the sample, base yaw/pitch/roll)
//   planner_support.csv    per planner cycle: the contact phases of the horizon with the
//                          stance feet (the support polygons the ZMP rows use)
//   controller_ticks.csv   per control tick: the body reference and the measured base,
//                          the HAA-to-foot distance per leg (the eq 4.22 quantity), the
//                          planned stance and the estimated contact per leg
//   contact_events.csv     per leg event: lift-off, touch-down (planned / early / late),
//                          missed touch-down
//   controller_timing.csv  one row per measured duration (wall clock, for the report's
//                          histograms): kind (tick | wbc | planner_cycle), duration_us
// The records are fixed-size; the buffers are reserved at construction (Reserve*), the
// control thread appends without allocating (full buffers drop new records, counted).
// The planner records are appended in the planner thread. All positions world [m].
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace stride::app {

struct FootholdRecord {
  double t = 0.0;  // controller time of the planner request [s]
  int leg = 0;
  std::array<double, 2> lip{}, corrected{}, qp{};  // world xy [m]
  std::array<double, 3> target{};                  // world [m], after PlaceOnTerrain
  int correction = 0;                              // foothold::TerrainCorrection
  std::array<double, 2> edge{};                    // P_r_Edge (valid when correction != 0)
  int placement = 0;                               // foothold::TerrainPlacement
  double swing_terrain_max = 0.0;                  // [m], NaN unknown
  int edge_switch = 0;                             // foothold::EdgeSwitch
  double pair_rise = 0.0;                          // [m] to the other pair's footholds (edge found)
};

struct PlanSampleRecord {
  double t = 0.0;    // controller time of the plan's start [s]
  double tau = 0.0;  // time into the plan [s]
  std::array<double, 3> com{};
  std::array<double, 2> zmp{};  // ZMP of the sample on the plane z = z_plane (no L_dot)
  std::array<double, 3> ypr{};  // yaw pitch roll [rad]
};

struct SupportRecord {
  double t = 0.0;        // controller time of the plan's start [s]
  double t_start = 0.0;  // phase start in the plan [s]
  double duration = 0.0;
  std::array<bool, 4> stance{};
  std::array<std::array<double, 3>, 4> foot{};  // stance feet (world)
};

struct TickRecord {
  double t = 0.0;
  std::array<float, 3> com_ref{}, com{};    // [m]
  std::array<float, 3> ypr_ref{}, ypr{};    // [rad]
  std::array<float, 4> reach_foot{};        // |p_reach - p_foot| [m] (model::ReachCentre, eq 4.22)
  std::array<std::uint8_t, 4> stance{};     // planned (scheduler) stance
  std::array<std::uint8_t, 4> contact{};    // estimated contact (255: no estimate)
  std::array<float, 4> foot_force{};        // estimated normal force [N] (NaN: no estimate)
  std::array<float, 3> p_base{}, v_base{};  // the estimator's base position [m], world velocity [m/s]
};

enum class ContactEventKind : int { kLiftoff, kTouchdown, kEarlyTouchdown, kLateTouchdown, kMissedTouchdown };
const char* ToString(ContactEventKind kind);

struct ContactEventRecord {
  double t = 0.0;
  int leg = 0;
  ContactEventKind kind = ContactEventKind::kTouchdown;
  std::array<double, 3> foot{};  // foot position at the event [m]
};

// reserved record counts: ten minutes of walking at 20 planner cycles and 400 ticks a second
inline constexpr std::size_t kLogPlannerCycles = 12000;
inline constexpr std::size_t kLogPlanSamplesPerCycle = 12;
inline constexpr std::size_t kLogSupportPhasesPerCycle = 10;
inline constexpr std::size_t kLogTicks = 240000;
inline constexpr std::size_t kLogContactEvents = 20000;

// Appends while below the reserved capacity; returns false (and counts) when full.
template <typename T>
bool AppendRecord(std::vector<T>& buffer, const T& record, std::uint64_t* dropped) {
  if (buffer.size() >= buffer.capacity()) {
    ++*dropped;
    return false;
  }
  buffer.push_back(record);
  return true;
}

// The CSV files (throw std::runtime_error naming a file that cannot be written; each is
// written atomically).
void WriteFootholdLog(const std::string& path, const std::vector<FootholdRecord>& records);
void WritePlanLog(const std::string& path, const std::vector<PlanSampleRecord>& records);
void WriteSupportLog(const std::string& path, const std::vector<SupportRecord>& records);
void WriteTickLog(const std::string& path, const std::vector<TickRecord>& records);
void WriteContactEventLog(const std::string& path, const std::vector<ContactEventRecord>& records);
// tick_us and wbc_us in microseconds, planner_cycle_ms in milliseconds (written as us).
void WriteTimingLog(const std::string& path, const std::vector<double>& tick_us, const std::vector<double>& wbc_us,
                    const std::vector<double>& planner_cycle_ms);

}  // namespace stride::app
