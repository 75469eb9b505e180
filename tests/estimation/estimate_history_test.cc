// The estimate history: interpolation between the estimates around a stamp (exact for
// motion linear in time and rotation at a constant rate about a fixed axis, the truth
// evaluated at the stamp), the ends of the ring, a stamp going back, and no allocation.
#include "estimation/estimate_history.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "test_support/malloc_counter.h"

namespace stride::estimation {
namespace {

constexpr std::int64_t kTickNs = 2'500'000;

// linear in time: position, velocity, rates, joints, covariance; orientation turning at a
// constant rate about a fixed axis
struct Truth {
  static model::BaseState Base(double t) {
    model::BaseState b;
    b.p_world_base = Eigen::Vector3d(0.3, -0.1, 0.5) + t * Eigen::Vector3d(0.4, 0.2, -0.05);
    b.v_world_base = Eigen::Vector3d(0.4, 0.2, -0.05) + t * Eigen::Vector3d(1.0, 0.0, 2.0);
    b.omega_base = Eigen::Vector3d(0.1, -0.2, 0.3) + t * Eigen::Vector3d(0.0, 3.0, 0.0);
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(1.5 * t, Eigen::Vector3d(0, 1, 1).normalized()));
    b.quat_world_base = {q.w(), q.x(), q.y(), q.z()};
    return b;
  }
  static model::Vector12 Joints(double t) { return model::Vector12::LinSpaced(-1.0, 1.0) * (1.0 + t); }
  static BaseCovariance Covariance(double t) {
    BaseCovariance c;
    c.p_world_base = (1e-4 + 1e-3 * t) * Eigen::Matrix3d::Identity();
    c.v_world_base = 1e-3 * Eigen::Matrix3d::Identity();
    c.theta_base = (1e-5 * (1.0 + t)) * Eigen::Matrix3d::Ones() + 1e-5 * Eigen::Matrix3d::Identity();
    return c;
  }
};

void PushTruth(EstimateHistory& h, std::int64_t k) {
  const double t = k * 2.5e-3;
  const BaseCovariance c = Truth::Covariance(t);
  h.Push(k * kTickNs, Truth::Base(t), Truth::Joints(t), &c);
}

TEST(EstimateHistory, InterpolatesBetweenTheEstimatesAroundTheStamp) {
  EstimateHistory h;
  for (std::int64_t k = 0; k < 50; ++k) PushTruth(h, k);
  for (const std::int64_t stamp : {std::int64_t{0}, 17 * kTickNs + 1, 30 * kTickNs + 1'234'567, 49 * kTickNs}) {
    TimedEstimate e;
    ASSERT_EQ(h.At(stamp, e), HistoryLookup::kInterpolated) << stamp;
    const double t = stamp * 1e-9;
    const model::BaseState b = Truth::Base(t);
    EXPECT_EQ(e.stamp_ns, stamp);
    EXPECT_LT((e.base.p_world_base - b.p_world_base).norm(), 1e-12);
    EXPECT_LT((e.base.v_world_base - b.v_world_base).norm(), 1e-12);
    EXPECT_LT((e.base.omega_base - b.omega_base).norm(), 1e-12);
    // slerp between two samples of a constant-rate rotation is that rotation
    const Eigen::Quaterniond qe(e.base.quat_world_base[0], e.base.quat_world_base[1], e.base.quat_world_base[2],
                                e.base.quat_world_base[3]);
    const Eigen::Quaterniond qt(b.quat_world_base[0], b.quat_world_base[1], b.quat_world_base[2], b.quat_world_base[3]);
    EXPECT_LT(qe.angularDistance(qt), 1e-10);
    EXPECT_LT((e.q - Truth::Joints(t)).norm(), 1e-12);
    ASSERT_TRUE(e.has_covariance);
    EXPECT_LT((e.covariance.p_world_base - Truth::Covariance(t).p_world_base).norm(), 1e-15);
    EXPECT_LT((e.covariance.theta_base - Truth::Covariance(t).theta_base).norm(), 1e-15);
  }
}

TEST(EstimateHistory, TheEndsOfTheRing) {
  EstimateHistory h;
  TimedEstimate e;
  EXPECT_EQ(h.At(0, e), HistoryLookup::kEmpty);
  // more than the capacity: the oldest go
  for (std::int64_t k = 0; k < kEstimateHistoryCapacity + 40; ++k) PushTruth(h, k);
  EXPECT_EQ(h.size(), kEstimateHistoryCapacity);
  EXPECT_EQ(h.oldest_stamp_ns(), 40 * kTickNs);
  EXPECT_EQ(h.newest_stamp_ns(), (kEstimateHistoryCapacity + 39) * kTickNs);
  e.stamp_ns = -7;
  EXPECT_EQ(h.At(40 * kTickNs - 1, e), HistoryLookup::kTooOld);
  EXPECT_EQ(e.stamp_ns, -7) << "untouched";
  EXPECT_EQ(h.At(40 * kTickNs, e), HistoryLookup::kInterpolated);
  EXPECT_EQ(e.stamp_ns, 40 * kTickNs);
  // well after the newest: the newest as it is
  EXPECT_EQ(h.At(h.newest_stamp_ns() + kMaxExtrapolationNs + 1, e), HistoryLookup::kAfterNewest);
  EXPECT_EQ(e.stamp_ns, h.newest_stamp_ns());
  EXPECT_LT((e.base.p_world_base - Truth::Base(h.newest_stamp_ns() * 1e-9).p_world_base).norm(), 1e-12);
  // an estimate without covariance: interpolations touching it have none
  h.Push(h.newest_stamp_ns() + kTickNs, Truth::Base(0.0), Truth::Joints(0.0), nullptr);
  EXPECT_EQ(h.At(h.newest_stamp_ns() - kTickNs / 2, e), HistoryLookup::kInterpolated);
  EXPECT_FALSE(e.has_covariance);
  // time going back (a new run): the history starts again
  PushTruth(h, 3);
  EXPECT_EQ(h.size(), 1);
  EXPECT_EQ(h.At(2 * kTickNs, e), HistoryLookup::kTooOld);
}

// the stance feet come with the estimate: between two estimates only the legs in stance at
// both (a foot that lifted or touched down in between is not trusted on the ground)
TEST(EstimateHistory, StanceMaskIsTheLegsInStanceAtBothEstimates) {
  EstimateHistory h;
  h.Push(0, Truth::Base(0.0), Truth::Joints(0.0), nullptr, 0b1111);
  h.Push(kTickNs, Truth::Base(2.5e-3), Truth::Joints(2.5e-3), nullptr, 0b1001);
  TimedEstimate e;
  ASSERT_EQ(h.At(0, e), HistoryLookup::kInterpolated);
  EXPECT_EQ(e.stance_mask, 0b1111);
  ASSERT_EQ(h.At(kTickNs / 2, e), HistoryLookup::kInterpolated);
  EXPECT_EQ(e.stance_mask, 0b1001);
  ASSERT_EQ(h.At(kTickNs + 1000, e), HistoryLookup::kExtrapolated);
  EXPECT_EQ(e.stance_mask, 0b1001);
  h.Push(2 * kTickNs, Truth::Base(5e-3), Truth::Joints(5e-3), nullptr);  // none given: no stance
  ASSERT_EQ(h.At(2 * kTickNs, e), HistoryLookup::kInterpolated);
  EXPECT_EQ(e.stance_mask, 0);
}

// a stamp just after the newest estimate (a depth frame exposed when the joints' sample of
// the same state was taken a millisecond earlier): the newest moved on at its velocity and
// body rate, exact for a base moving at a constant velocity and turning at a constant rate
TEST(EstimateHistory, ExtrapolatesAShortWayAtTheNewestVelocityAndRate) {
  const Eigen::Vector3d v(0.4, -0.1, 0.05), omega(0.3, -0.5, 0.8);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -1, 2).normalized()));
  const auto base = [&](double t) {
    model::BaseState b;
    b.p_world_base = Eigen::Vector3d(0.1, 0.2, 0.5) + t * v;
    b.v_world_base = v;
    b.omega_base = omega;
    const Eigen::Quaterniond q = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm() * t, omega.normalized()));
    b.quat_world_base = {q.w(), q.x(), q.y(), q.z()};
    return b;
  };
  EstimateHistory h;
  for (std::int64_t k = 0; k < 10; ++k) h.Push(k * kTickNs, base(k * 2.5e-3), Truth::Joints(0.0), nullptr);
  TimedEstimate e;
  const std::int64_t stamp = h.newest_stamp_ns() + 1'250'000;
  ASSERT_EQ(h.At(stamp, e), HistoryLookup::kExtrapolated);
  EXPECT_EQ(e.stamp_ns, stamp);
  const model::BaseState truth = base(stamp * 1e-9);
  EXPECT_LT((e.base.p_world_base - truth.p_world_base).norm(), 1e-12);
  const Eigen::Quaterniond qe(e.base.quat_world_base[0], e.base.quat_world_base[1], e.base.quat_world_base[2],
                              e.base.quat_world_base[3]);
  const Eigen::Quaterniond qt(truth.quat_world_base[0], truth.quat_world_base[1], truth.quat_world_base[2],
                              truth.quat_world_base[3]);
  EXPECT_LT(qe.angularDistance(qt), 1e-12);
  // the bound
  EXPECT_EQ(h.At(h.newest_stamp_ns() + kMaxExtrapolationNs, e), HistoryLookup::kExtrapolated);
  EXPECT_EQ(h.At(h.newest_stamp_ns() + kMaxExtrapolationNs + 1, e), HistoryLookup::kAfterNewest);
  EXPECT_EQ(e.stamp_ns, h.newest_stamp_ns());
}

TEST(EstimateHistory, PushAndAtDoNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  EstimateHistory h;
  std::size_t allocations = 0;
  TimedEstimate e;
  {
    stride::testing::MallocCounter counter;
    for (std::int64_t k = 0; k < 3 * kEstimateHistoryCapacity; ++k) {
      PushTruth(h, k);
      h.At(k * kTickNs - kTickNs / 3, e);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace stride::estimation
