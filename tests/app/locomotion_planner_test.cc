// The locomotion planner's cycle on the shipped configuration: the robot stands in its
// stand pose on flat ground and trots (or stands); what the planner hands the loop.
#include "app/locomotion_planner.h"

#include <gtest/gtest.h>

#include <limits>

#include "foothold/foothold_config.h"
#include "gait/gait_pattern.h"
#include "model/robot_model.h"
#include "motion/motion_config.h"
#include "motion/torso_control.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

class LocomotionPlannerTest : public ::testing::Test {
 protected:
  LocomotionPlannerTest() : model_(testing::SourcePath("models/anymal/anymal.xml")), data_(model_) {
    gaits_.push_back(gait::LoadGaitPattern(testing::SourcePath("config/gaits/trot.yaml")));
    model::BaseState base;
    base.p_world_base = {0.0, 0.0, model_.KeyframeBaseHeight("stand")};
    model::SetState(model_, data_, base, model_.KeyframeJoints("stand"), model::Vector12::Zero());
  }

  LocomotionPlanner MakePlanner() const {
    return LocomotionPlanner(motion::LoadMotionConfig(testing::SourcePath("config/motion/motion_optimizer.yaml")),
                             motion::LoadTorsoControlConfig(testing::SourcePath("config/motion/torso_control.yaml")),
                             foothold::LoadFootholdConfigFile(testing::SourcePath("config/foothold/foothold.yaml")));
  }

  // the standing robot, walking (or not) at vx, `ticks` control periods into the gait
  PlannerRequest Request(bool walk, double vx, int ticks) const {
    PlannerRequest r;
    r.id = 1;
    r.t = 10.0;
    r.scheduler.Configure(&gaits_);
    r.scheduler.SetRequest(walk, 0);
    for (int k = 0; k < ticks; ++k) r.scheduler.Advance(r.dt_tick);
    r.p_world_com = model::CenterOfMass(model_, data_);
    double foot_z = 0.0;
    for (int leg = 0; leg < 4; ++leg) {
      r.p_world_foot[leg] = model::FootPosition(model_, data_, leg);
      r.p_world_foot_stance[leg] = r.p_world_foot[leg];
      r.p_world_hip[leg] = model::HipPosition(model_, data_, leg);
      // CoM -> reach centre in the base frame, as LocomotionController measures it (the base
      // is level at yaw 0 here, so the base frame is the world's)
      r.p_base_com_reach[leg] = model::ReachCentre(model_, data_, leg) - r.p_world_com;
      foot_z += 0.25 * r.p_world_foot[leg].z();
    }
    r.v_heading_des = {vx, 0.0};
    r.nominal_height = r.p_world_com.z() - foot_z - 0.03;
    return r;
  }

  model::RobotModel model_;
  model::RobotData data_;
  std::vector<gait::GaitPattern> gaits_;
};

TEST_F(LocomotionPlannerTest, TrotPlanStartsAtTheRobotAndMovesForward) {
  LocomotionPlanner planner = MakePlanner();
  const PlannerRequest r = Request(true, 0.3, 40);
  ASSERT_EQ(r.scheduler.mode(), gait::GaitMode::kWalk);
  PlannerResult out;
  planner.Cycle(r, nullptr, nullptr, &out);
  ASSERT_TRUE(out.valid);
  EXPECT_TRUE(out.sqp_ok);
  EXPECT_EQ(out.request_id, r.id);
  EXPECT_EQ(out.t_start, r.t);
  EXPECT_EQ(planner.stats().cycles, 1u);
  BodyReference start, later;
  EvaluateReference(out.plan, 0.0, &start);
  EXPECT_LT((start.p_com - r.p_world_com).norm(), 0.01);  // starts at the measured CoM
  EvaluateReference(out.plan, 0.5 * out.plan.duration(), &later);
  EXPECT_GT(later.p_com.x(), r.p_world_com.x());
  EXPECT_GT(later.v_com.x(), 0.1);
  EXPECT_LT(later.v_com.x(), 0.5);
  EXPECT_LT(std::abs(later.p_com.y()), 0.05);
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d& f = out.foothold[leg];
    // flat ground: at the feet's height, beside the hip, not behind it when walking forward
    EXPECT_NEAR(f.z(), r.p_world_foot[leg].z(), 1e-6) << gait::kLegNames[leg];
    EXPECT_LT(std::abs(f.y() - r.p_world_hip[leg].y()), 0.15) << gait::kLegNames[leg];
    EXPECT_GT(f.x(), r.p_world_hip[leg].x() - 0.05) << gait::kLegNames[leg];
    EXPECT_LT(f.x(), r.p_world_hip[leg].x() + 0.35) << gait::kLegNames[leg];
  }
}

TEST_F(LocomotionPlannerTest, StandingPlanHoldsTheBody) {
  LocomotionPlanner planner = MakePlanner();
  const PlannerRequest r = Request(false, 0.0, 10);
  ASSERT_EQ(r.scheduler.mode(), gait::GaitMode::kStand);
  PlannerResult out;
  planner.Cycle(r, nullptr, nullptr, &out);
  ASSERT_TRUE(out.valid);
  for (double t = 0.0; t <= out.plan.duration(); t += 0.05) {
    BodyReference ref;
    EvaluateReference(out.plan, t, &ref);
    EXPECT_LT((ref.p_com.head<2>() - r.p_world_com.head<2>()).norm(), 0.02) << "t " << t;
  }
  for (int leg = 0; leg < 4; ++leg) EXPECT_LT((out.foothold[leg] - r.p_world_foot[leg]).norm(), 1e-9);
}

TEST_F(LocomotionPlannerTest, CyclesAreDeterministicAndWarmStartsAgree) {
  LocomotionPlanner a = MakePlanner(), b = MakePlanner();
  const PlannerRequest r = Request(true, 0.3, 40);
  PlannerResult out_a, out_b;
  a.Cycle(r, nullptr, nullptr, &out_a);
  b.Cycle(r, nullptr, nullptr, &out_b);
  ASSERT_TRUE(out_a.valid && out_b.valid);
  EXPECT_EQ(out_a.plan.states, out_b.plan.states);
  for (int leg = 0; leg < 4; ++leg) EXPECT_EQ(out_a.foothold[leg], out_b.foothold[leg]);
  // the next cycle, 20 ticks later, regularised with the previous plan, stays close to it
  PlannerRequest next = Request(true, 0.3, 60);
  next.id = 2;
  next.t = r.t + 20 * r.dt_tick;
  BodyReference predicted;
  EvaluateReference(out_a.plan, next.t - out_a.t_start, &predicted);
  next.p_world_com = predicted.p_com;
  next.v_world_com = predicted.v_com;
  PlannerResult out_next;
  a.Cycle(next, &out_a, nullptr, &out_next);
  ASSERT_TRUE(out_next.valid);
  EXPECT_TRUE(out_next.sqp_ok);
  BodyReference again, before;
  EvaluateReference(out_next.plan, 0.2, &again);
  EvaluateReference(out_a.plan, 0.2 + next.t - out_a.t_start, &before);
  EXPECT_LT((again.p_com - before.p_com).norm(), 0.03);
}

// A failed SQP (here: a NaN CoM in the request) keeps the last solved plan while it
// still covers the coming 0.2 s; after that, or without one, the regularizer stands in.
TEST_F(LocomotionPlannerTest, AFailedSqpKeepsTheLastSolvedPlanWhileItCoversTheNearFuture) {
  LocomotionPlanner planner = MakePlanner();
  const PlannerRequest r = Request(true, 0.3, 40);
  PlannerResult solved;
  planner.Cycle(r, nullptr, nullptr, &solved);
  ASSERT_TRUE(solved.sqp_ok);
  PlannerRequest bad = Request(true, 0.3, 60);
  bad.id = 2;
  bad.t = r.t + 20 * r.dt_tick;
  bad.p_world_com.x() = std::numeric_limits<double>::quiet_NaN();
  PlannerResult kept;
  planner.Cycle(bad, &solved, nullptr, &kept);
  ASSERT_TRUE(kept.valid);
  EXPECT_TRUE(kept.sqp_ok);
  EXPECT_EQ(kept.request_id, bad.id);
  EXPECT_EQ(kept.t_start, solved.t_start);  // the same plan, on its own clock
  EXPECT_EQ(kept.plan.states, solved.plan.states);
  EXPECT_EQ(kept.plan.junction_times, solved.plan.junction_times);
  EXPECT_EQ(planner.stats().sqp_failures, 1u);
  EXPECT_EQ(planner.stats().previous_plans_kept, 1u);
  // the same failure once the last plan ends within 0.2 s: the regularizer, flagged
  PlannerRequest late = bad;
  late.t = solved.t_start + solved.plan.duration() - 0.1;
  PlannerResult fallback;
  planner.Cycle(late, &solved, nullptr, &fallback);
  ASSERT_TRUE(fallback.valid);
  EXPECT_FALSE(fallback.sqp_ok);
  EXPECT_EQ(fallback.t_start, late.t);
  EXPECT_EQ(planner.stats().sqp_failures, 2u);
  EXPECT_EQ(planner.stats().previous_plans_kept, 1u);
  // and without a previous plan
  PlannerResult first;
  planner.Cycle(bad, nullptr, nullptr, &first);
  EXPECT_FALSE(first.sqp_ok);
  EXPECT_EQ(planner.stats().previous_plans_kept, 1u);
}

}  // namespace
}  // namespace stride::app
