// ContactEstimator against independent truth: the contact forces MuJoCo applies to the
// feet while the robot stands, shifts its weight, lifts the left-front foot and puts it
// down again (tests/estimation/contact_sim.h drives it like stride-sim does).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "contact_sim.h"
#include "estimation/contact_config.h"
#include "estimation/contact_estimator.h"

namespace stride::estimation {
namespace {

using testing_util::ContactSim;
using testing_util::SmoothStep;
using testing_util::Truth;

constexpr int kLifted = 0;  // LF
// timeline [s]: stand, move the base 8 cm towards RH (away from the RF-LH diagonal),
// unload LF (the feed-forward blends from four to three feet), lift LF 8 cm, hold, lower
// it at 0.2 m/s to 2 cm below the ground; from the planned touch-down (the target
// crosses the ground) the feed-forward loads LF again
constexpr double kShiftStart = 0.5, kShiftEnd = 1.0, kShift = 0.08;  // m
constexpr double kUnloadStart = 1.0, kUnloadEnd = 1.2;
constexpr double kLiftStart = 1.2, kLiftEnd = 1.5;
constexpr double kLowerStart = 1.8;
constexpr double kLiftHeight = 0.08, kLowerSpeed = 0.2, kLowerDepth = -0.02;   // m, m/s, m
constexpr double kPlannedTouchdown = kLowerStart + kLiftHeight / kLowerSpeed;  // 2.2
constexpr double kLoadEnd = kPlannedTouchdown + 0.2;
constexpr double kEnd = 2.7;
constexpr double kSettled = 0.1;  // the robot starts just touching the ground and sinks in

struct ScenarioOptions {
  double torque_noise = 0.0;  // N m, Gaussian per joint and tick
  unsigned seed = 1;
};

struct Tick {
  double t = 0.0;
  Truth truth;
  // the truth through the observer's own first-order filter (eq 5): what a lag-free model
  // would leave of the error
  std::array<Eigen::Vector3d, hal::kNumLegs> f_world_foot_filtered{};
  ContactEstimate estimate;
  ContactEstimateStatus status = ContactEstimateStatus::kOk;
};

std::vector<Tick> RunLiftScenario(const ContactEstimatorConfig& config, const ScenarioOptions& options = {}) {
  const model::RobotModel model(testing_util::RobotPath());
  model::RobotData data(model), ik_data(model);
  ContactEstimator estimator;
  estimator.Configure(model, config);
  ContactSim sim;
  std::mt19937 rng(options.seed);

  // nominal foot positions in the base frame
  const model::Vector12 q_stand = model.KeyframeJoints("stand");
  model::SetState(model, ik_data, model::BaseState{}, q_stand, model::Vector12::Zero());
  std::array<Eigen::Vector3d, hal::kNumLegs> p_nominal;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) p_nominal[leg] = model::FootPosition(model, ik_data, leg);

  std::vector<Tick> ticks;
  testing_util::DriveCommand command;
  command.q_des = q_stand;
  const int n = static_cast<int>(std::lround(kEnd / sim.dt_tick()));
  for (int k = 0; k < n; ++k) {
    const double t = sim.d()->time;
    // foot targets in the base frame (feet forward-left = base backward-right)
    const double shift = kShift * SmoothStep(t, kShiftStart, kShiftEnd);
    std::array<Eigen::Vector3d, hal::kNumLegs> p_target;
    for (int leg = 0; leg < hal::kNumLegs; ++leg) p_target[leg] = p_nominal[leg] + Eigen::Vector3d(shift, shift, 0);
    const double lowered = std::clamp((t - kLowerStart) * kLowerSpeed, 0.0, kLiftHeight - kLowerDepth);
    p_target[kLifted].z() += kLiftHeight * SmoothStep(t, kLiftStart, kLiftEnd) - lowered;
    command.q_des = testing_util::LegIk(model, ik_data, p_target, command.q_des);
    // feed-forward: gravity compensation, blended between four and three feet
    const double on_three = SmoothStep(t, kUnloadStart, kUnloadEnd) - SmoothStep(t, kPlannedTouchdown, kLoadEnd);
    model::SetState(model, data, sim.Base(), Eigen::Map<const model::Vector12>(sim.d()->qpos + 7),
                    model::Vector12::Zero());
    command.tau_ff = (1.0 - on_three) * model::GravityCompensationTorques(model, data, {true, true, true, true}) +
                     on_three * model::GravityCompensationTorques(model, data, {false, true, true, true});

    Tick tick;
    tick.truth = sim.Step(command);
    tick.t = sim.d()->time;
    // the controller's side: state estimate, model state, contact estimate
    const hal::RobotState state = sim.State(&rng, options.torque_noise);
    model::SetState(model, data, sim.Base(), Eigen::Map<const model::Vector12>(state.q.data()),
                    Eigen::Map<const model::Vector12>(state.qd.data()));
    tick.status = estimator.Update(model, data, state);
    const double gamma = 1.0 - std::exp(-config.observer_gain_per_s * sim.dt_tick());
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      tick.f_world_foot_filtered[leg] =
          ticks.empty()
              ? tick.truth.f_world_foot[leg]
              : Eigen::Vector3d(ticks.back().f_world_foot_filtered[leg] +
                                gamma * (tick.truth.f_world_foot[leg] - ticks.back().f_world_foot_filtered[leg]));
    }
    tick.estimate = estimator.estimate();
    ticks.push_back(tick);
  }
  return ticks;
}

// first tick index in [from, end) where pred holds, or -1
template <typename Pred>
int FirstTick(const std::vector<Tick>& ticks, double from, Pred pred) {
  for (size_t k = 0; k < ticks.size(); ++k) {
    if (ticks[k].t >= from && pred(ticks[k])) return static_cast<int>(k);
  }
  return -1;
}

struct ForceError {
  double max_normal = 0.0, mean_normal = 0.0, max_tangential = 0.0, max_norm = 0.0;
};

ForceError ErrorIn(const std::vector<Tick>& ticks, double t0, double t1, const std::vector<int>& legs,
                   bool filtered_truth = false) {
  ForceError e;
  int samples = 0;
  for (const Tick& k : ticks) {
    if (k.t < t0 || k.t >= t1) continue;
    for (int leg : legs) {
      const Eigen::Vector3d d =
          k.estimate.f_world_foot[leg] - (filtered_truth ? k.f_world_foot_filtered[leg] : k.truth.f_world_foot[leg]);
      e.max_normal = std::max(e.max_normal, std::abs(d.z()));
      e.mean_normal += std::abs(d.z());
      e.max_tangential = std::max(e.max_tangential, d.head<2>().norm());
      e.max_norm = std::max(e.max_norm, d.norm());
      ++samples;
    }
  }
  e.mean_normal /= std::max(samples, 1);
  return e;
}

void Print(const char* what, const ForceError& e) {
  std::printf("[ contact ] %-34s normal max %6.2f N mean %5.2f N, tangential max %6.2f N\n", what, e.max_normal,
              e.mean_normal, e.max_tangential);
}

TEST(ContactEstimatorMujoco, ForcesMatchMujocoInStanceAndEventsMatchItsContactState) {
  const ContactEstimatorConfig config;
  const std::vector<Tick> ticks = RunLiftScenario(config);
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.front().status, ContactEstimateStatus::kInitialized);
  for (size_t k = 1; k < ticks.size(); ++k) ASSERT_EQ(ticks[k].status, ContactEstimateStatus::kOk) << k;

  // the scenario does what it says: LF leaves the ground and comes back, the rest stand
  const int truth_on = FirstTick(ticks, kLowerStart, [](const Tick& k) { return k.truth.contact[kLifted]; });
  ASSERT_GT(truth_on, 0);
  int truth_off = truth_on;  // the first tick of the contact-free run before the touch-down
  while (truth_off > 0 && !ticks[truth_off - 1].truth.contact[kLifted]) --truth_off;
  ASSERT_LT(ticks[truth_off].t, kLiftStart + 0.1);
  ASSERT_GT(ticks[truth_off].t, kUnloadStart);
  for (const Tick& k : ticks) {
    for (int leg = 1; leg < 4; ++leg) ASSERT_TRUE(k.truth.contact[leg]) << "t " << k.t << " leg " << leg;
  }
  // the weight is carried: the truth's normal forces add up to about m g in stance
  double fz = 0.0;
  for (int leg = 0; leg < 4; ++leg) fz += ticks[static_cast<size_t>(0.45 / 0.0025)].truth.f_world_foot[leg].z();
  EXPECT_NEAR(fz, 52.13 * 9.81, 10.0);

  // forces: quiet stance on four legs, the weight shift, three legs with LF in the air
  const ForceError stand = ErrorIn(ticks, 0.25, kShiftStart, {0, 1, 2, 3});
  const ForceError shift = ErrorIn(ticks, kShiftStart, kShiftEnd, {0, 1, 2, 3});
  const ForceError three = ErrorIn(ticks, kLiftEnd + 0.05, kLowerStart, {0, 1, 2, 3});
  const ForceError after = ErrorIn(ticks, kLoadEnd, kEnd, {0, 1, 2, 3});
  Print("four-leg stance", stand);
  Print("weight shift (moving base)", shift);
  Print("three legs, LF in the air", three);
  Print("four legs after the touch-down", after);
  EXPECT_LT(stand.max_normal, 1.0);
  EXPECT_LT(stand.max_tangential, 1.0);
  EXPECT_LT(shift.max_normal, 12.0);  // mostly the 1/K = 6.7 ms lag while the loads move
  EXPECT_LT(shift.max_tangential, 8.0);
  EXPECT_LT(three.max_normal, 6.0);
  EXPECT_LT(after.max_norm, 8.0);
  // against the truth through the observer's filter: the model's own error
  const ForceError shift_f = ErrorIn(ticks, kShiftStart, kShiftEnd, {0, 1, 2, 3}, true);
  const ForceError three_f = ErrorIn(ticks, kLiftEnd + 0.05, kLowerStart, {0, 1, 2, 3}, true);
  const ForceError after_f = ErrorIn(ticks, kLoadEnd, kEnd, {0, 1, 2, 3}, true);
  Print("weight shift, vs filtered truth", shift_f);
  Print("three legs, vs filtered truth", three_f);
  Print("after touch-down, vs filtered truth", after_f);
  EXPECT_LT(shift_f.max_normal, 6.0);  // a stick-slip transient of LF near 0.97 s; mean 0.6 N
  EXPECT_LT(three_f.max_normal, 3.0);
  EXPECT_LT(after_f.max_norm, 4.0);

  // events: lift-off within a few ticks of MuJoCo losing the contact, touch-down within a
  // few ticks of MuJoCo's first contact; no other leg ever changes its flag
  const int est_off = FirstTick(ticks, kSettled, [](const Tick& k) { return !k.estimate.contact[kLifted]; });
  const int est_on = FirstTick(ticks, kLowerStart, [](const Tick& k) { return k.estimate.contact[kLifted]; });
  const int truth_above_on = FirstTick(
      ticks, kLowerStart, [&](const Tick& k) { return k.truth.f_world_foot[kLifted].z() > config.force_on_n; });
  ASSERT_GE(est_off, 0);
  ASSERT_GE(est_on, 0);
  const int truth_below_off = FirstTick(
      ticks, kUnloadStart, [&](const Tick& k) { return k.truth.f_world_foot[kLifted].z() < config.force_off_n; });
  std::printf(
      "[ contact ] lift-off: estimate %+d ticks after MuJoCo's contact ended (t %.4f s), "
      "%+d after MuJoCo's force fell below force_off_n\n",
      est_off - truth_off, ticks[truth_off].t, est_off - truth_below_off);
  std::printf(
      "[ contact ] touch-down: estimate %+d ticks after MuJoCo's first contact (t %.4f s), "
      "%+d after MuJoCo's force passed force_on_n\n",
      est_on - truth_on, ticks[truth_on].t, est_on - truth_above_on);
  // the slow unloading passes force_off_n well before the contact ends: the estimate
  // follows the force within a few ticks and is never later than the contact's end
  EXPECT_LE(est_off - truth_off, 3);
  EXPECT_LE(std::abs(est_off - truth_below_off), 6);
  EXPECT_LE(est_on - truth_on, 4);
  EXPECT_GE(est_on - truth_on, 0);
  EXPECT_LE(std::abs(est_on - truth_above_on), 3);
  for (size_t k = 0; k < ticks.size(); ++k) {
    if (ticks[k].t < kSettled) continue;
    for (int leg = 1; leg < 4; ++leg) ASSERT_TRUE(ticks[k].estimate.contact[leg]) << k << " leg " << leg;
    const bool lf_between = static_cast<int>(k) >= est_off && static_cast<int>(k) < est_on;
    ASSERT_EQ(ticks[k].estimate.contact[kLifted], !lf_between) << "tick " << k;
  }
  EXPECT_TRUE(ticks[est_off].estimate.lifted_off[kLifted]);
  EXPECT_TRUE(ticks[est_on].estimate.touched_down[kLifted]);
  // the swing leg in the air: small force estimate (its own inertia is in the model)
  double max_air = 0.0;
  for (const Tick& k : ticks) {
    if (k.t > kLiftEnd && k.t < kLowerStart) max_air = std::max(max_air, k.estimate.f_world_foot[kLifted].norm());
  }
  std::printf("[ contact ] LF in the air: |f| estimate max %.2f N\n", max_air);
  EXPECT_LT(max_air, 5.0);
}

// 0.5 N m of torque noise per joint and tick: the force estimate stays within a few N
// and the hysteresis keeps the flags from chattering (one lift-off, one touch-down).
TEST(ContactEstimatorMujoco, TorqueNoiseDoesNotMakeTheFlagsChatter) {
  const ContactEstimatorConfig config;
  ScenarioOptions options;
  options.torque_noise = 0.5;
  options.seed = 7;
  const std::vector<Tick> ticks = RunLiftScenario(config, options);
  std::array<int, 4> changes{};
  for (size_t k = 1; k < ticks.size(); ++k) {
    if (ticks[k].t < kSettled) continue;
    for (int leg = 0; leg < 4; ++leg) {
      changes[leg] += ticks[k].estimate.contact[leg] != ticks[k - 1].estimate.contact[leg];
    }
  }
  EXPECT_EQ(changes[kLifted], 2);
  for (int leg = 1; leg < 4; ++leg) EXPECT_EQ(changes[leg], 0) << "leg " << leg;
  const ForceError stand = ErrorIn(ticks, 0.25, kShiftStart, {0, 1, 2, 3});
  Print("four-leg stance, 0.5 N m noise", stand);
  EXPECT_LT(stand.max_normal, 8.0);
}

}  // namespace
}  // namespace stride::estimation
