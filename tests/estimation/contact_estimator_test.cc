// ContactEstimator: known answers on the controller model, the hysteresis, the status
// values, the real-time contract (no allocation) and the strict configuration file.
#include "estimation/contact_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "config/strict_yaml.h"
#include "estimation/contact_config.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::estimation {
namespace {

std::string RobotPath() { return testing::SourcePath("models/anymal/anymal.xml"); }
std::string ConfigPath() { return testing::SourcePath("config/estimation/contact.yaml"); }

struct Pose {
  model::BaseState base;
  model::Vector12 q;
};

Pose Standing(const model::RobotModel& model) {
  Pose p;
  p.base.p_world_base = {0.1, -0.2, model.KeyframeBaseHeight("stand")};
  p.base.quat_world_base = Eigen::Vector4d(1.0, 0.03, -0.04, 0.2).normalized();
  p.q = model.KeyframeJoints("stand");
  return p;
}

// Joint torques that hold `pose` at rest against ground forces f on the feet (world,
// at the contact points, the sphere's bottom along the ground normal n_i):
// S^T tau = G - sum J_i^T f_i on the joint rows.
using Normals = std::array<Eigen::Vector3d, 4>;
const Normals kUp = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(),
                     Eigen::Vector3d::UnitZ()};
hal::RobotState StaticState(const model::RobotModel& model, model::RobotData& data, const Pose& pose,
                            const std::array<Eigen::Vector3d, 4>& f, std::int64_t stamp_ns, const Normals& n = kUp) {
  model::SetState(model, data, pose.base, pose.q, model::Vector12::Zero());
  model::Vector18 g;
  model::GravityForces(model, data, g);
  model::Vector18 tau_ext = model::Vector18::Zero();
  Eigen::Matrix<double, 3, model::kNv, Eigen::RowMajor> J;
  const mjModel* m = model.mj();
  for (int leg = 0; leg < 4; ++leg) {
    const int site = model.foot_site(leg);
    const Eigen::Vector3d p = model::FootPosition(model, data, leg) - 0.03 * n[leg];
    mj_jac(m, data.mj(), J.data(), nullptr, p.data(), m->site_bodyid[site]);
    tau_ext += J.transpose() * f[leg];
  }
  hal::RobotState s;
  s.stamp_ns = stamp_ns;
  for (int j = 0; j < 12; ++j) {
    s.q[j] = pose.q[j];
    s.tau[j] = g[6 + j] - tau_ext[6 + j];
  }
  return s;
}

TEST(ContactEstimator, StaticForcesAreRecoveredExactly) {
  const model::RobotModel model(RobotPath());
  model::RobotData data(model);
  ContactEstimator estimator;
  ContactEstimatorConfig config;
  config.jacobian_damping_m2 = 1e-12;  // eq (6) without regularisation: exact
  estimator.Configure(model, config);
  const Pose pose = Standing(model);
  const std::array<Eigen::Vector3d, 4> f = {Eigen::Vector3d(10, -5, 140), Eigen::Vector3d(-8, 3, 120),
                                            Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 20, 200)};
  for (int k = 0; k < 50; ++k) {
    const hal::RobotState s = StaticState(model, data, pose, f, 2500000 * k);
    const ContactEstimateStatus status = estimator.Update(model, data, s);
    EXPECT_EQ(status, k == 0 ? ContactEstimateStatus::kInitialized : ContactEstimateStatus::kOk);
    for (int leg = 0; leg < 4; ++leg) {
      EXPECT_LT((estimator.estimate().f_world_foot[leg] - f[leg]).norm(), 1e-6) << "tick " << k << " leg " << leg;
      EXPECT_NEAR(estimator.estimate().normal_force[leg], f[leg].z(), 1e-6);
    }
  }
  // the shipped damping (1e-6 m^2) costs about 1e-4 of the force here
  estimator.Configure(model, ContactEstimatorConfig{});
  estimator.Update(model, data, StaticState(model, data, pose, f, 0));
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_LT((estimator.estimate().f_world_foot[leg] - f[leg]).norm(), 1e-4 * f[leg].norm() + 1e-9);
  }
  // initialised loaded: flags at once, without events
  EXPECT_EQ(estimator.contact(), (std::array<bool, 4>{true, true, false, true}));
  EXPECT_EQ(estimator.counters().touchdowns, (std::array<std::uint64_t, 4>{}));
  EXPECT_EQ(estimator.counters().initializations, 1u);
}

TEST(ContactEstimator, GroundNormalGivesTheNormalComponent) {
  const model::RobotModel model(RobotPath());
  model::RobotData data(model);
  ContactEstimator estimator;
  ContactEstimatorConfig config;
  config.jacobian_damping_m2 = 1e-12;
  estimator.Configure(model, config);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, 0.0, 1.0).normalized();
  estimator.SetGroundNormal(1, 5.0 * n);
  estimator.SetGroundNormal(2, Eigen::Vector3d::Zero());   // ignored
  estimator.SetGroundNormal(9, Eigen::Vector3d::UnitX());  // ignored
  const std::array<Eigen::Vector3d, 4> f = {Eigen::Vector3d(0, 0, 100), Eigen::Vector3d(50, 0, 100),
                                            Eigen::Vector3d(0, 0, 100), Eigen::Vector3d(0, 0, 100)};
  // the normal moves the contact point of leg 1 too (the sphere's radius along -n)
  Normals normals = kUp;
  normals[1] = n;
  estimator.Update(model, data, StaticState(model, data, Standing(model), f, 0, normals));
  EXPECT_LT((estimator.estimate().f_world_foot[1] - f[1]).norm(), 1e-6);
  EXPECT_NEAR(estimator.estimate().normal_force[1], n.dot(f[1]), 1e-6);
  EXPECT_NEAR(estimator.estimate().normal_force[2], f[2].z(), 1e-6);
}

// the flag needs ticks_on ticks above force_on_n and ticks_off ticks below force_off_n;
// values between the thresholds keep it
TEST(ContactEstimator, HysteresisNeedsConsecutiveTicks) {
  const model::RobotModel model(RobotPath());
  model::RobotData data(model);
  ContactEstimatorConfig config;
  config.observer_gain_per_s = 1e4;  // gamma = 1: the per-tick value, to test the flags alone
  config.ticks_on = 3;
  config.ticks_off = 2;
  ContactEstimator estimator;
  estimator.Configure(model, config);
  const Pose pose = Standing(model);
  const auto force = [](double fz) {
    return std::array<Eigen::Vector3d, 4>{Eigen::Vector3d(0, 0, fz), Eigen::Vector3d(0, 0, 150),
                                          Eigen::Vector3d(0, 0, 150), Eigen::Vector3d(0, 0, 150)};
  };
  // LF estimate: 0 N, then {70, 70, 0 (breaks the run), 70, 70, 70 (contact), 45, 45,
  // 20, 45, 20, 20 (off)}; eq (4) averages the torques of two ticks, so the applied
  // force is f_k = 2 e_k - f_{k-1} for the estimate e_k
  const std::vector<double> e = {0, 70, 70, 0, 70, 70, 70, 45, 45, 20, 45, 20, 20, 45};
  const std::vector<bool> expect = {false, false, false, false, false, false, true,
                                    true,  true,  true,  true,  true,  false, false};
  double f_prev = 0.0;
  for (size_t k = 0; k < e.size(); ++k) {
    const double fz = k == 0 ? e[0] : 2.0 * e[k] - f_prev;
    f_prev = fz;
    estimator.Update(model, data, StaticState(model, data, pose, force(fz), 2500000 * static_cast<std::int64_t>(k)));
    EXPECT_NEAR(estimator.estimate().normal_force[0], e[k], 0.05) << "tick " << k;
    EXPECT_EQ(estimator.contact(0), expect[k]) << "tick " << k;
    EXPECT_EQ(estimator.estimate().touched_down[0], k == 6) << "tick " << k;
    EXPECT_EQ(estimator.estimate().lifted_off[0], k == 12) << "tick " << k;
    EXPECT_TRUE(estimator.contact(3));
  }
  EXPECT_EQ(estimator.counters().touchdowns[0], 1u);
  EXPECT_EQ(estimator.counters().liftoffs[0], 1u);
}

TEST(ContactEstimator, StatusValuesInsteadOfExceptions) {
  const model::RobotModel model(RobotPath());
  model::RobotData data(model);
  ContactEstimator estimator;
  const Pose pose = Standing(model);
  const std::array<Eigen::Vector3d, 4> f = {Eigen::Vector3d(0, 0, 130), Eigen::Vector3d(0, 0, 130),
                                            Eigen::Vector3d(0, 0, 130), Eigen::Vector3d(0, 0, 130)};
  hal::RobotState s = StaticState(model, data, pose, f, 0);
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kNotConfigured);
  estimator.Configure(model, ContactEstimatorConfig{});
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kInitialized);
  s.stamp_ns += 2500000;
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kOk);
  // a NaN torque: counted, outputs kept, the observer re-initialises on the next good tick
  s.stamp_ns += 2500000;
  s.tau[4] = std::nan("");
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kInvalidInput);
  EXPECT_EQ(estimator.counters().invalid_inputs, 1u);
  EXPECT_TRUE(estimator.contact(1));
  s = StaticState(model, data, pose, f, s.stamp_ns + 2500000);
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kInitialized);
  // a stamp going backwards or a gap longer than max_tick_s re-initialises too
  s.stamp_ns -= 1;
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kInitialized);
  s.stamp_ns += 30000000;
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kInitialized);
  s.stamp_ns += 2500000;
  EXPECT_EQ(estimator.Update(model, data, s), ContactEstimateStatus::kOk);
  EXPECT_EQ(estimator.counters().initializations, 4u);
  // re-initialisations keep the flags: no spurious events
  for (int leg = 0; leg < 4; ++leg) EXPECT_EQ(estimator.counters().touchdowns[leg], 0u);
  EXPECT_STREQ(ToString(ContactEstimateStatus::kInvalidInput), "invalid_input");
}

TEST(ContactEstimator, ConfigureRejectsBadConfigs) {
  const model::RobotModel model(RobotPath());
  ContactEstimator estimator;
  ContactEstimatorConfig c;
  c.force_off_n = c.force_on_n;  // no hysteresis
  EXPECT_THROW(estimator.Configure(model, c), std::invalid_argument);
  c = ContactEstimatorConfig{};
  c.ticks_on = 0;
  EXPECT_THROW(estimator.Configure(model, c), std::invalid_argument);
  c = ContactEstimatorConfig{};
  c.observer_gain_per_s = std::nan("");
  EXPECT_THROW(estimator.Configure(model, c), std::invalid_argument);
}

// Update on a moving state sequence makes no heap allocation (MuJoCo's functions use
// the mjData stack; everything else is fixed-size)
TEST(ContactEstimator, UpdateDoesNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counter unavailable (ASan)";
  const model::RobotModel model(RobotPath());
  model::RobotData data(model);
  ContactEstimator estimator;
  estimator.Configure(model, ContactEstimatorConfig{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<hal::RobotState> states(200);
  std::vector<model::BaseState> bases(200);
  const Pose pose = Standing(model);
  for (size_t k = 0; k < states.size(); ++k) {
    bases[k] = pose.base;
    bases[k].v_world_base = {0.3 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
    bases[k].omega_base = {0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)};
    states[k].stamp_ns = 2500000 * static_cast<std::int64_t>(k);
    for (int j = 0; j < 12; ++j) {
      states[k].q[j] = pose.q[j] + 0.05 * u(rng);
      states[k].qd[j] = 2.0 * u(rng);
      states[k].tau[j] = 20.0 * u(rng);
    }
  }
  std::size_t allocations = 0;
  double sum = 0.0;
  for (size_t k = 0; k < states.size(); ++k) {
    const model::Vector12 q = Eigen::Map<const model::Vector12>(states[k].q.data());
    const model::Vector12 qd = Eigen::Map<const model::Vector12>(states[k].qd.data());
    model::SetState(model, data, bases[k], q, qd);
    testing::MallocCounter counter;
    estimator.Update(model, data, states[k]);
    allocations += counter.count();
    sum += estimator.estimate().normal_force[0];
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(sum));
  // the counter sees allocations: the check can fail
  static void* (*volatile allocate)(std::size_t) = std::malloc;
  testing::MallocCounter counter;
  void* p = allocate(64);
  EXPECT_GE(counter.count(), 1u);
  std::free(p);
}

std::string ShippedText() {
  std::ifstream file(ConfigPath());
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST(ContactConfig, DefaultsEqualTheShippedFile) {
  const ContactConfig c = LoadContactConfigFile(ConfigPath());
  EXPECT_TRUE(c.estimator == ContactEstimatorConfig{});
  EXPECT_TRUE(c.touchdown == gait::TouchdownConfig{});
  EXPECT_TRUE(c == ContactConfig{});
}

TEST(ContactConfig, UnknownKeyNamesFileLineAndKey) {
  std::string text = ShippedText();
  text.replace(text.find("  force_off_n:"), 14, "  force_of_n: ");
  try {
    LoadContactConfigString(text, "contact_test.yaml");
    FAIL() << "accepted a misspelt key";
  } catch (const config::ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("contact_test.yaml:"), std::string::npos) << message;
    EXPECT_NE(message.find("force_of_n"), std::string::npos) << message;
  }
  text = ShippedText();
  text.replace(text.find("  max_extension_s:"), 18, "  max_extention_s:");
  EXPECT_THROW(LoadContactConfigString(text, "contact_test.yaml"), config::ConfigError);
}

TEST(ContactConfig, RangesAndHysteresisAreChecked) {
  std::string text = ShippedText();
  text.replace(text.find("ticks_on: 2"), 11, "ticks_on: 0");
  try {
    LoadContactConfigString(text, "contact_test.yaml");
    FAIL() << "accepted ticks_on 0";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("contact_estimator.ticks_on"), std::string::npos) << e.what();
  }
  text = ShippedText();
  text.replace(text.find("force_off_n: 30.0"), 17, "force_off_n: 90.0");  // above force_on_n
  EXPECT_THROW(LoadContactConfigString(text, "contact_test.yaml"), config::ConfigError);
  text = ShippedText();
  text.replace(text.find("early_min_swing_phase: 0.5"), 26, "early_min_swing_phase: 1.5");
  EXPECT_THROW(LoadContactConfigString(text, "contact_test.yaml"), config::ConfigError);
  text = ShippedText();
  text.replace(text.find("observer_gain_per_s: 150.0"), 26, "observer_gain_per_s: .nan ");
  EXPECT_THROW(LoadContactConfigString(text, "contact_test.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace stride::estimation
