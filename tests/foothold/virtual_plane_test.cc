#include "foothold/virtual_plane.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <random>

namespace stride::foothold {
namespace {

void ExpectRotation(const Eigen::Matrix3d& R) {
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

TEST(VirtualPlane, FlatFeetGiveHorizontalPlaneAtFootprintCentre) {
  const std::array<Eigen::Vector3d, 4> feet = {Eigen::Vector3d(0.4, 0.3, 0.1), Eigen::Vector3d(0.4, -0.3, 0.1),
                                               Eigen::Vector3d(-0.4, 0.3, 0.1), Eigen::Vector3d(-0.4, -0.3, 0.1)};
  const VirtualPlane plane = FitVirtualPlane(feet, Eigen::Vector3d::UnitX());
  EXPECT_TRUE(plane.fitted);
  EXPECT_TRUE(plane.p_world_origin.isApprox(Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_TRUE(plane.R_world_plane.isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_NEAR(plane.HeightAt(3.0, -2.0), 0.1, 1e-14);
}

TEST(VirtualPlane, RecoversTiltedPlaneThroughStanceFeet) {
  // z = 0.2 x - 0.1 y + 0.3, footprint rotated by 30 deg in yaw
  const double a = 0.2, b = -0.1, d = 0.3;
  const double yaw = 0.5236;
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  std::array<Eigen::Vector3d, 4> feet;
  const std::array<Eigen::Vector2d, 4> local = {Eigen::Vector2d(0.45, 0.3), {0.45, -0.3}, {-0.45, 0.3}, {-0.45, -0.3}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d xy = Eigen::Vector2d(1.0, 2.0) + Rz * local[i];
    feet[i] = {xy.x(), xy.y(), a * xy.x() + b * xy.y() + d};
  }
  const VirtualPlane plane = FitVirtualPlane(feet, FootprintHeading(feet));
  ASSERT_TRUE(plane.fitted);
  EXPECT_NEAR(plane.slope_x, a, 1e-12);
  EXPECT_NEAR(plane.slope_y, b, 1e-12);
  EXPECT_NEAR(plane.offset, d, 1e-12);
  // normal (-a, -b, 1) / |.| (hand computed: |.| = sqrt(1.05))
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, 0.1, 1.0) / std::sqrt(1.05);
  EXPECT_LT((plane.normal_world() - n).norm(), 1e-12);
  ExpectRotation(plane.R_world_plane);
  // origin: footprint centre (1, 2) on the plane
  EXPECT_LT((plane.p_world_origin - Eigen::Vector3d(1.0, 2.0, 0.2 - 0.2 + 0.3)).norm(), 1e-12);
  // x axis: the footprint heading (yaw 30 deg) tilted into the plane
  const Eigen::Vector3d x = plane.R_world_plane.col(0);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), yaw, 1e-12);
  EXPECT_NEAR(x.dot(n), 0.0, 1e-12);
  // every foot lies in the plane (plane z = 0)
  for (const auto& f : feet) EXPECT_NEAR(plane.ToPlane(f).z(), 0.0, 1e-12);
  // projection along gravity keeps world xy
  const Eigen::Vector3d hip(1.3, 2.2, 0.9);
  const Eigen::Vector3d on_plane = plane.PlanePointToWorld(plane.ProjectAlongGravity(hip));
  EXPECT_NEAR(on_plane.x(), 1.3, 1e-12);
  EXPECT_NEAR(on_plane.y(), 2.2, 1e-12);
  EXPECT_NEAR(on_plane.z(), a * 1.3 + b * 2.2 + d, 1e-12);
}

TEST(VirtualPlane, MatchesIndependentLeastSquaresOnNoisyFeet) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::array<Eigen::Vector3d, 4> feet = {Eigen::Vector3d(0.5, 0.3, 0), Eigen::Vector3d(0.4, -0.3, 0),
                                         Eigen::Vector3d(-0.4, 0.35, 0), Eigen::Vector3d(-0.45, -0.25, 0)};
  for (auto& f : feet) f.z() = 0.1 * f.x() + noise(rng);
  Eigen::Matrix<double, 4, 3> A;
  Eigen::Vector4d z;
  for (int i = 0; i < 4; ++i) {
    A.row(i) << feet[i].x(), feet[i].y(), 1.0;
    z(i) = feet[i].z();
  }
  const Eigen::Vector3d abd = A.colPivHouseholderQr().solve(z);
  const VirtualPlane plane = FitVirtualPlane(feet, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(plane.slope_x, abd(0), 1e-12);
  EXPECT_NEAR(plane.slope_y, abd(1), 1e-12);
  EXPECT_NEAR(plane.offset, abd(2), 1e-12);
}

TEST(VirtualPlane, CollinearFeetFallBackToHorizontal) {
  const std::array<Eigen::Vector3d, 3> feet = {Eigen::Vector3d(0, 0, 0.0), Eigen::Vector3d(1, 0, 0.3),
                                               Eigen::Vector3d(2, 0, 0.6)};
  const VirtualPlane plane = FitVirtualPlane(feet, Eigen::Vector3d::UnitX());
  EXPECT_FALSE(plane.fitted);
  EXPECT_EQ(plane.slope_x, 0.0);
  EXPECT_NEAR(plane.offset, 0.3, 1e-12);
  EXPECT_TRUE(plane.R_world_plane.isApprox(Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace stride::foothold
