// Reading back what the controller thought: at a time, the footholds of the latest
// planner cycle, the stance feet of the plan's phase that covers that time, and the
// latest contact estimate; missing logs leave their part empty.
#include "sim/video_overlay_log.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

constexpr const char* kFootholds =
    "t,leg,lip_x,lip_y,corrected_x,corrected_y,qp_x,qp_y,target_x,target_y,target_z,correction,edge_x,edge_y,"
    "placement,swing_terrain_max\n"
    "4.0000,RF,0,0,0,0,0,0,0.40,-0.30,0.03,none,0,0,safe,nan\n"
    "4.0000,LH,0,0,0,0,0,0,-0.38,0.30,0.03,none,0,0,safe,nan\n"
    "4.0500,LF,0,0,0,0,0,0,0.60,0.30,0.18,step_over,1.5,0.3,safe,0.15\n";

constexpr const char* kSupport =
    "t,t_start,duration,LF_stance,LF_x,LF_y,LF_z,RF_stance,RF_x,RF_y,RF_z,LH_stance,LH_x,LH_y,LH_z,RH_stance,RH_x,"
    "RH_y,RH_z\n"
    "4.0000,0.0000,0.4000,1,0.38,0.30,0.03,0,0.38,-0.30,0.03,0,-0.38,0.30,0.03,1,-0.38,-0.30,0.03\n"
    "4.0000,0.4000,0.4000,0,0.38,0.30,0.03,1,0.40,-0.30,0.03,1,-0.38,0.30,0.03,0,-0.38,-0.30,0.03\n"
    "4.0500,0.0000,0.3500,1,0.38,0.30,0.03,0,0.38,-0.30,0.03,0,-0.38,0.30,0.03,1,-0.38,-0.30,0.03\n";

constexpr const char* kTicks =
    "t,LF_stance,RF_stance,LH_stance,RH_stance,LF_contact,RF_contact,LH_contact,RH_contact\n"
    "4.0000,1,0,0,1,1,0,0,1\n"
    "4.0025,1,0,0,1,,0,1,1\n";

std::string RunDir(bool footholds, bool support, bool ticks) {
  const std::string dir = testing::ScratchDir();
  if (footholds) std::ofstream(dir + "/planner_footholds.csv") << kFootholds;
  if (support) std::ofstream(dir + "/planner_support.csv") << kSupport;
  if (ticks) std::ofstream(dir + "/controller_ticks.csv") << kTicks;
  return dir;
}

TEST(OverlayLog, FootholdsAreThoseOfTheLatestCycle) {
  const OverlayLog log = OverlayLog::Load(RunDir(true, false, false));
  const OverlayState at_4 = log.At(4.02);
  EXPECT_FALSE(at_4.foothold[0].has_value());
  ASSERT_TRUE(at_4.foothold[1].has_value());
  EXPECT_EQ((*at_4.foothold[1])[0], 0.40);
  ASSERT_TRUE(at_4.foothold[2].has_value());
  EXPECT_EQ((*at_4.foothold[2])[1], 0.30);
  EXPECT_FALSE(at_4.foothold[3].has_value());
  const OverlayState later = log.At(5.0);  // the 4.05 cycle planned LF only
  ASSERT_TRUE(later.foothold[0].has_value());
  EXPECT_EQ((*later.foothold[0])[2], 0.18);
  EXPECT_FALSE(later.foothold[1].has_value());
  for (const auto& f : log.At(3.9).foothold) EXPECT_FALSE(f.has_value()) << "before the first plan";
}

TEST(OverlayLog, SupportIsThePhaseThatCoversTheTime) {
  const OverlayLog log = OverlayLog::Load(RunDir(false, true, false));
  // cycle 4.00: phase 0 from 4.00 (LF, RH), phase 1 from 4.40 (RF, LH); the 4.05 cycle
  // replaces it from 4.05 on
  const OverlayState first = log.At(4.01);
  EXPECT_TRUE(first.support_stance[0]);
  EXPECT_TRUE(first.support_stance[3]);
  EXPECT_FALSE(first.support_stance[1]);
  const OverlayState next_cycle = log.At(4.30);
  EXPECT_TRUE(next_cycle.support_stance[0]);
  EXPECT_FALSE(next_cycle.support_stance[2]);
  const OverlayState past_horizon = log.At(4.50);  // beyond 4.05 + 0.35: the cycle's last phase
  EXPECT_TRUE(past_horizon.support_stance[3]);
  EXPECT_EQ(past_horizon.support_foot[3][0], -0.38);
}

TEST(OverlayLog, SupportOfALaterPhaseOfTheSameCycle) {
  const std::string dir = testing::ScratchDir();
  std::ofstream(dir + "/planner_support.csv") << std::string(kSupport).substr(0, std::string(kSupport).rfind("4.0500"));
  const OverlayState s = OverlayLog::Load(dir).At(4.45);
  EXPECT_FALSE(s.support_stance[0]);
  EXPECT_TRUE(s.support_stance[1]);
  EXPECT_TRUE(s.support_stance[2]);
  EXPECT_EQ(s.support_foot[1][0], 0.40);
}

TEST(OverlayLog, ContactEstimateOfTheLatestTick) {
  const OverlayLog log = OverlayLog::Load(RunDir(false, false, true));
  const OverlayState first = log.At(4.001);
  EXPECT_EQ(first.contact[0], ContactEstimate::kContact);
  EXPECT_EQ(first.contact[1], ContactEstimate::kNoContact);
  const OverlayState second = log.At(4.01);
  EXPECT_EQ(second.contact[0], ContactEstimate::kUnknown);  // an empty cell: no estimate
  EXPECT_EQ(second.contact[2], ContactEstimate::kContact);
  EXPECT_EQ(log.At(1.0).contact[3], ContactEstimate::kUnknown);
}

TEST(OverlayLog, MissingLogsLeaveTheirPartEmpty) {
  const OverlayLog none = OverlayLog::Load(RunDir(false, false, false));
  EXPECT_TRUE(none.empty());
  const OverlayState s = none.At(5.0);
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_FALSE(s.foothold[leg].has_value());
    EXPECT_FALSE(s.support_stance[leg]);
    EXPECT_EQ(s.contact[leg], ContactEstimate::kUnknown);
  }
}

TEST(OverlayLog, MalformedLogsAreErrorsNamingTheFile) {
  const std::string dir = testing::ScratchDir();
  std::ofstream(dir + "/controller_ticks.csv") << "t,LF_contact,RF_contact,LH_contact,RH_contact\n"
                                                  "4.0,1,1,1,1\n3.9,1,1,1,1\n";
  try {
    OverlayLog::Load(dir);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("controller_ticks.csv:3: 't' goes back in time"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir + "/controller_ticks.csv", std::ios::trunc) << "t,LF_contact\n4.0,1\n";
  EXPECT_THROW(OverlayLog::Load(dir), std::runtime_error);  // no RF_contact column
}

}  // namespace
}  // namespace stride::sim
