#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "config/strict_yaml.h"
#include "gait/gait_pattern.h"

namespace stride::gait {
namespace {

const char* kGaits[] = {"static_walk", "static_walk_no_stance", "trot", "flying_trot", "pace",
                        "flying_pace", "dynamic_lateral_walk"};

std::string GaitFile(const std::string& name) {
  return std::string(STRIDE_SOURCE_DIR) + "/config/gaits/" + name + ".yaml";
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = std::string(STRIDE_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// brute-force stance set at time t, independent of the event logic
std::array<bool, kNumLegs> StanceAt(const GaitPattern& p, double start_phase, double t) {
  std::array<bool, kNumLegs> s{};
  for (int i = 0; i < kNumLegs; ++i) s[i] = InStance(p, i, start_phase + t / p.stride_duration);
  return s;
}

TEST(GaitPattern, AllShippedGaitsLoad) {
  for (const char* name : kGaits) {
    const GaitPattern p = LoadGaitPattern(GaitFile(name));
    EXPECT_EQ(p.name, name);
  }
}

TEST(GaitPattern, HorizonsOfTable63) {
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("static_walk")).horizon, 1.7);
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("static_walk_no_stance")).horizon, 1.4);
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("trot")).horizon, 0.9);
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("flying_trot")).horizon, 0.65);
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("pace")).horizon, 1.1);
  EXPECT_DOUBLE_EQ(LoadGaitPattern(GaitFile("flying_pace")).horizon, 0.6);
}

TEST(GaitPattern, UnknownKeyNamesFileLineAndKey) {
  const std::string path = WriteTemp("bad_gait.yaml",
                                     "name: x\nstride_duration: 1\nhorizon: 1\nlegs:\n"
                                     "  LF: {phase_offset: 0, duty_factor: 0.5}\n"
                                     "  RF: {phase_offset: 0, duty_factor: 0.5}\n"
                                     "  LH: {phase_offset: 0, duty_factor: 0.5}\n"
                                     "  RH: {phase_offset: 0, duty_fator: 0.5}\n");
  try {
    LoadGaitPattern(path);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_gait.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("duty_f"), std::string::npos) << msg;
  }
}

TEST(GaitPattern, OutOfRangeDutyFactorIsAnError) {
  const std::string path = WriteTemp("bad_duty.yaml",
                                     "name: x\nstride_duration: 1\nhorizon: 1\nlegs:\n"
                                     "  LF: {phase_offset: 0, duty_factor: 1.5}\n"
                                     "  RF: {phase_offset: 0, duty_factor: 0.5}\n"
                                     "  LH: {phase_offset: 0, duty_factor: 0.5}\n"
                                     "  RH: {phase_offset: 0, duty_factor: 0.5}\n");
  try {
    LoadGaitPattern(path);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    // located at the leg's mapping (line 5), naming the key
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_duty.yaml:5:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("LF.duty_factor"), std::string::npos) << msg;
  }
  const std::string timing = WriteTemp("bad_horizon.yaml",
                                       "name: x\nstride_duration: 1\nhorizon: -1\nlegs:\n"
                                       "  LF: {phase_offset: 0, duty_factor: 0.5}\n"
                                       "  RF: {phase_offset: 0, duty_factor: 0.5}\n"
                                       "  LH: {phase_offset: 0, duty_factor: 0.5}\n"
                                       "  RH: {phase_offset: 0, duty_factor: 0.5}\n");
  try {
    LoadGaitPattern(timing);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_horizon.yaml:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("horizon"), std::string::npos) << msg;
  }
}

// the schedule matches the brute-force stance sets, is contiguous and covers the horizon
TEST(ContactSchedule, MatchesBruteForceForEveryGaitAndStartPhase) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* name : kGaits) {
    const GaitPattern p = LoadGaitPattern(GaitFile(name));
    for (int trial = 0; trial < 20; ++trial) {
      const double s0 = trial == 0 ? 0.0 : u(rng);
      const double horizon = trial < 2 ? p.horizon : 0.3 + 2.0 * u(rng);
      const ContactSchedule s = BuildContactSchedule(p, s0, horizon, 1e-6);
      ASSERT_FALSE(s.phases.empty());
      double t = 0.0;
      for (size_t k = 0; k < s.phases.size(); ++k) {
        const ContactPhase& ph = s.phases[k];
        EXPECT_NEAR(ph.t_start, t, 1e-12);
        EXPECT_GT(ph.duration, 0.0);
        if (k > 0) {
          EXPECT_NE(ph.stance, s.phases[k - 1].stance) << name;
        }
        for (double f : {0.01, 0.5, 0.99}) {
          EXPECT_EQ(ph.stance, StanceAt(p, s0, ph.t_start + f * ph.duration))
              << name << " phase " << k << " start_phase " << s0;
        }
        t += ph.duration;
      }
      EXPECT_NEAR(t, horizon, 1e-12);
    }
  }
}

TEST(ContactSchedule, ExpectedPhaseStructureOverOneStride) {
  struct Expect {
    const char* name;
    size_t phases;
    int min_stance, max_stance;
    bool flight;
  };
  const Expect expects[] = {{"static_walk", 8, 3, 4, false},
                            {"static_walk_no_stance", 4, 3, 3, false},
                            {"trot", 4, 2, 4, false},
                            {"flying_trot", 4, 0, 2, true},
                            {"pace", 4, 2, 4, false},
                            {"flying_pace", 4, 0, 2, true},
                            {"dynamic_lateral_walk", 8, 2, 3, false}};
  for (const Expect& e : expects) {
    const GaitPattern p = LoadGaitPattern(GaitFile(e.name));
    const ContactSchedule s = BuildContactSchedule(p, 0.0, p.stride_duration);
    EXPECT_EQ(s.phases.size(), e.phases) << e.name;
    int lo = 4, hi = 0;
    for (const ContactPhase& ph : s.phases) {
      lo = std::min(lo, ph.num_stance());
      hi = std::max(hi, ph.num_stance());
      EXPECT_EQ(ph.full_flight(), ph.num_stance() == 0);
    }
    EXPECT_EQ(lo, e.min_stance) << e.name;
    EXPECT_EQ(hi, e.max_stance) << e.name;
    EXPECT_EQ(s.has_full_flight(), e.flight) << e.name;
  }
}

TEST(ContactSchedule, TrotPairsAreDiagonalAndPacePairsLateral) {
  const GaitPattern trot = LoadGaitPattern(GaitFile("trot"));
  for (const ContactPhase& ph : BuildContactSchedule(trot).phases) {
    EXPECT_EQ(ph.stance[0], ph.stance[3]);  // LF with RH
    EXPECT_EQ(ph.stance[1], ph.stance[2]);  // RF with LH
  }
  const GaitPattern pace = LoadGaitPattern(GaitFile("pace"));
  for (const ContactPhase& ph : BuildContactSchedule(pace).phases) {
    EXPECT_EQ(ph.stance[0], ph.stance[2]);  // LF with LH
    EXPECT_EQ(ph.stance[1], ph.stance[3]);  // RF with RH
  }
}

TEST(ContactSchedule, ShortEventsAreMerged) {
  GaitPattern p;
  p.name = "almost_trot";
  p.stride_duration = 1.0;
  p.horizon = 1.0;
  p.phase_offset = {0.0, 0.5, 0.5, 0.0005};  // RH lands 0.5 ms after LF
  p.duty_factor = {0.5, 0.5, 0.5, 0.5};
  const ContactSchedule s = BuildContactSchedule(p, 0.0, 1.0, 1e-3);
  for (const ContactPhase& ph : s.phases) EXPECT_GE(ph.duration, 1e-3 - 1e-12);
}

}  // namespace
}  // namespace stride::gait
