// The EKF's analytic Jacobians (estimation/ekf_model.h (P2), (M2)) against central finite
// differences of the nominal propagation and measurement functions on the manifold
// (BoxPlus / BoxMinus), at random states with large rates and a long step so every
// block (including the dt^2 and right-Jacobian terms) matters.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "estimation/ekf_model.h"

namespace stride::estimation {
namespace {

EkfState RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto v3 = [&](double s) { return Eigen::Vector3d(s * u(rng), s * u(rng), s * u(rng)); };
  EkfState x;
  x.r_world_imu = v3(1.0);
  x.v_world_imu = v3(1.0);
  x.q_world_imu = ExpQuat(v3(2.0));
  x.b_accel_imu = v3(0.3);
  x.b_gyro_imu = v3(0.1);
  for (auto& p : x.p_world_foot) p = v3(1.0);
  return x;
}

TEST(EkfModelTest, ExpLogRoundTripAndRightJacobian) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d phi(2 * u(rng), 2 * u(rng), 0.5 * u(rng));
    EXPECT_LT((LogQuat(ExpQuat(phi)) - phi).norm(), 1e-12);
    // Exp(phi + d) = Exp(phi) Exp(Jr d)
    const Eigen::Vector3d d = 1e-6 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d lhs = LogQuat(ExpQuat(phi).conjugate() * ExpQuat(phi + d));
    EXPECT_LT((lhs - RightJacobian(phi) * d).norm(), 1e-11);
  }
  EXPECT_LT((LogQuat(ExpQuat(Eigen::Vector3d(1e-14, 0, 0))) - Eigen::Vector3d(1e-14, 0, 0)).norm(), 1e-20);
}

TEST(EkfModelTest, ProcessJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d g(0, 0, -9.81);
  for (int trial = 0; trial < 5; ++trial) {
    const EkfState x = RandomState(rng);
    ImuSample imu;
    imu.gyro_imu = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng));
    imu.accel_imu = Eigen::Vector3d(5 * u(rng), 5 * u(rng), 9.81 + 5 * u(rng));
    const double dt = 0.1;  // long: the second-order terms are large
    EkfMatrix F;
    ProcessJacobian(x, imu, dt, F);
    EkfState nominal;
    PropagateState(x, imu, g, dt, nominal);
    constexpr double kEps = 1e-6;
    EkfMatrix F_fd;
    for (int j = 0; j < kEkfErrorDim; ++j) {
      EkfVector e = EkfVector::Zero();
      e[j] = kEps;
      EkfState plus, minus;
      PropagateState(BoxPlus(x, e), imu, g, dt, plus);
      PropagateState(BoxPlus(x, -e), imu, g, dt, minus);
      F_fd.col(j) = (BoxMinus(plus, nominal) - BoxMinus(minus, nominal)) / (2 * kEps);
    }
    EXPECT_LT((F - F_fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial << "\nF - F_fd:\n" << (F - F_fd);
    // the check can fail: the off-identity blocks are there
    EXPECT_GT((F_fd - EkfMatrix::Identity()).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(EkfModelTest, MeasurementJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const EkfState x = RandomState(rng);
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      EkfMeasurementJacobian H;
      FootMeasurementJacobian(x, leg, H);
      constexpr double kEps = 1e-6;
      EkfMeasurementJacobian H_fd;
      for (int j = 0; j < kEkfErrorDim; ++j) {
        EkfVector e = EkfVector::Zero();
        e[j] = kEps;
        H_fd.col(j) =
            (PredictFootMeasurement(BoxPlus(x, e), leg) - PredictFootMeasurement(BoxPlus(x, -e), leg)) / (2 * kEps);
      }
      EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-8) << "leg " << leg;
    }
  }
}

TEST(EkfModelTest, ProcessNoiseOnlyOnStanceFeet) {
  EkfNoise n{0.1, 0.01, 0.001, 0.0001, 0.02};
  EkfMatrix Q;
  ProcessNoise(n, 0.0025, {true, false, true, false}, Q);
  EXPECT_NEAR(Q(kIdxV, kIdxV), 0.0025 * 0.01, 1e-15);
  EXPECT_NEAR(Q(FootIndex(0), FootIndex(0)), 0.0025 * 0.02 * 0.02, 1e-15);
  EXPECT_EQ(Q(FootIndex(1), FootIndex(1)), 0.0);
  EXPECT_TRUE(Q.isApprox(Q.transpose()));
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<EkfMatrix>(Q).eigenvalues().minCoeff(), -1e-18);
}

}  // namespace
}  // namespace stride::estimation
