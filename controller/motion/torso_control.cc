#include "motion/torso_control.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "config/strict_yaml.h"

namespace stride::motion {

void Validate(const TorsoControlConfig& c) {
  if (!(c.time_constant > 0.0)) throw std::invalid_argument("torso: time_constant must be > 0");
  if (!(c.pitch_scale >= 0.0 && c.pitch_scale <= 0.5)) {
    throw std::invalid_argument("torso: pitch_scale (lambda) must be in [0, 0.5]");
  }
  if (!std::isfinite(c.nominal_height)) throw std::invalid_argument("torso: nominal_height must be finite");
  if (!(c.knot_spacing > 0.0)) throw std::invalid_argument("torso: knot_spacing must be > 0");
}

TorsoControlConfig LoadTorsoControlConfig(const std::string& path) {
  const config::StrictMap root(config::LoadYamlFile(path), path, "");
  TorsoControlConfig c;
  c.time_constant = root.RequiredNumber("time_constant", config::Positive());
  c.pitch_scale = root.RequiredNumber("pitch_scale", config::Closed(0, 0.5));
  c.nominal_height = root.RequiredNumber("nominal_height", config::OpenClosed(0, 2));
  c.knot_spacing = root.RequiredNumber("knot_spacing", config::Positive());
  root.Finish();
  root.CheckValid([&] { Validate(c); });
  return c;
}

PlaneParameters FitPlane(const std::array<Eigen::Vector3d, gait::kNumLegs>& p,
                         const std::array<double, gait::kNumLegs>& heights) {
  // normal equations of F pi = psi, solved by complete orthogonal decomposition (the
  // pseudo-inverse on rank-deficient layouts); fixed-size, no allocation
  Eigen::Matrix<double, gait::kNumLegs, 3> F;
  Eigen::Matrix<double, gait::kNumLegs, 1> psi;
  for (int i = 0; i < gait::kNumLegs; ++i) {
    F.row(i) << p[i].x(), p[i].y(), 1.0;
    psi[i] = heights[i];
  }
  const Eigen::Vector3d pi = F.completeOrthogonalDecomposition().solve(psi);
  return {pi[0], pi[1], pi[2]};
}

PlaneParameters FitPlane(const std::array<Eigen::Vector3d, gait::kNumLegs>& p) {
  std::array<double, gait::kNumLegs> z;
  for (int i = 0; i < gait::kNumLegs; ++i) z[i] = p[i].z();
  return FitPlane(p, z);
}

void TorsoController::Configure(const TorsoControlConfig& config) {
  Validate(config);
  config_ = config;
}

void TorsoController::Reset(const PlaneParameters& plane) {
  stance_ = adapted_ = filtered_ = plane;
  initialised_ = true;
}

void TorsoController::Update(const TorsoInputs& in, double dt) {
  stance_ = FitPlane(in.p_stance);
  std::array<double, gait::kNumLegs> psi;
  for (int i = 0; i < gait::kNumLegs; ++i) {
    const double alpha = std::clamp(in.swing_phase[i], 0.0, 1.0);
    psi[i] = (1.0 - alpha) * in.p_stance[i].z() + alpha * in.p_target[i].z();
  }
  adapted_ = FitPlane(in.p_stance, psi);
  yaw_ = in.heading;
  if (!initialised_) {
    filtered_ = adapted_;
    initialised_ = true;
    return;
  }
  const double k = 1.0 - std::exp(-std::max(dt, 0.0) / config_.time_constant);
  filtered_.a += k * (adapted_.a - filtered_.a);
  filtered_.b += k * (adapted_.b - filtered_.b);
  filtered_.d += k * (adapted_.d - filtered_.d);
}

double TorsoController::pitch() const {
  const double slope = filtered_.a * std::cos(yaw_) + filtered_.b * std::sin(yaw_);
  return -std::atan(config_.pitch_scale * slope);
}

void TorsoController::MakePathRegularizer(const Eigen::Vector2d& xy_init, const Eigen::Vector2d& v_ref, double yaw_rate,
                                          double horizon, PathRegularizer* path) const {
  const int n = std::max(1, static_cast<int>(std::ceil(horizon / config_.knot_spacing - 1e-9)));
  const double theta = pitch();
  path->knots.clear();
  path->knots.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double t = horizon * i / n;
    const double dyaw = yaw_rate * t;
    // exact integral of a velocity v_ref rotating at yaw_rate (the chord of the arc)
    Eigen::Vector2d dxy = v_ref * t;
    if (std::abs(dyaw) > 1e-9) {
      dxy = (std::sin(0.5 * dyaw) / (0.5 * dyaw)) * (Eigen::Rotation2Dd(0.5 * dyaw) * (v_ref * t));
    }
    const Eigen::Vector2d xy = xy_init + dxy;
    const Eigen::Vector2d v = Eigen::Rotation2Dd(dyaw) * v_ref;
    PathKnot k;
    k.t = t;
    k.pose << xy.x(), xy.y(), filtered_.Height(xy.x(), xy.y()) + config_.nominal_height, yaw_ + dyaw, theta, 0.0;
    k.velocity << v.x(), v.y(), filtered_.a * v.x() + filtered_.b * v.y(), yaw_rate, 0.0, 0.0;
    path->knots.push_back(k);
  }
}

}  // namespace stride::motion
