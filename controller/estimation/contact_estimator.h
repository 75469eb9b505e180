// Foot contact estimation from proprioception: the measured joint torques, the joint
// positions and velocities, the estimated base state and the controller's rigid-body
// model. No simulator contact flags are used, so it works on the robot.
//
// Dynamics (model/robot_model.h coordinates, u = qvel, 18):
//
//   M(q) u_dot + h(q, u) + D u = S^T tau + tau_ext,   tau_ext = sum_i J_i(q)^T f_i   (1)
//
// h = Coriolis + centrifugal + gravity (MuJoCo qfrc_bias), D the model's joint damping
// (optional), S^T tau the measured joint torques on the joint rows, J_i the
// translational Jacobian (world frame, 3 x 18) of foot i's contact point (the foot
// sphere's centre moved by its radius against the ground normal) and f_i the ground
// reaction force on foot i [N, world frame].
//
// Generalized-momentum observer (De Luca; as on ANYmal and the MIT Cheetah). With the
// momentum p = M u, dp/dt = M u_dot + Mdot u, so
//
//   r_dot = K (tau_ext - r)                                                       (2)
//
// is realised without accelerations as r = K [p - p0 - int(beta + Mdot u + r) dt],
// beta = S^T tau - h - D u. Per control tick k (dt_k from the state stamps), integrating
// Mdot u by the trapezoidal rule over the tick:
//
//   int_k M u_dot dt = p_k - p_{k-1} - (M_k - M_{k-1}) (u_k + u_{k-1}) / 2
//                    = (M_k + M_{k-1}) / 2 (u_k - u_{k-1})                          (3)
//   tau_ext,k = (3) / dt_k - (beta_k + beta_{k-1}) / 2                               (4)
//   r_k = r_{k-1} + gamma (tau_ext,k - r_{k-1}),  gamma = 1 - exp(-K dt_k)           (5)
//
// (5) is (2) discretised exactly for a tau_ext constant over the tick: r is tau_ext
// low-passed with time constant 1 / K. Velocity noise enters as K M du (as in the
// continuous observer); no acceleration is differentiated.
// The first tick (and the first after Reset or a bad stamp gap) initialises r with the
// quasi-static value r = -beta (u_dot = 0) instead of 0, so the estimate starts loaded.
//
// Foot forces from the leg rows of r (each foot moves only its own leg's three joints):
//
//   J_leg,i^T f_i = r_leg,i,   f_i = (J_leg,i J_leg,i^T + lambda I)^-1 J_leg,i r_leg,i    (6)
//
// (damped least squares; lambda = jacobian_damping_m2 is negligible away from the
// stretched-knee singularity). The base rows of r minus sum_i J_base,i^T f_i are
// reported as the unexplained base wrench: forces on other parts of the robot (a shank
// on an edge, a body contact) and model error show there.
//
// Contact flag per leg with hysteresis on the normal component f_n,i = n_i . f_i
// (n_i the ground normal, default world z): no contact -> contact when f_n > force_on_n
// for ticks_on consecutive ticks; contact -> no contact when f_n < force_off_n for
// ticks_off consecutive ticks. After Configure / Reset the first flags are f_n > force_on_n
// at once (no events); a re-initialisation after a stamp gap keeps the hysteresis.
//
// Known errors (not modelled): joint friction (MuJoCo frictionloss 0.1 N m: < 1 N at
// the foot), the foot's contact moment (a rolling sphere), torque sampled once per tick
// while the drive torque varies inside it, errors of the base velocity estimate.
//
// Configuration: estimation/contact_config.h (config/estimation/contact.yaml).
// Lifecycle: Configure (may allocate, may throw) -> Reset -> Update per tick.
// Update is real-time safe: no allocation, no lock, no throw; problems are status values
// and counters.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::estimation {

struct ContactEstimatorConfig {
  double observer_gain_per_s = 150.0;    // K [1/s] of eq (2); time constant 1 / K
  double force_on_n = 60.0;              // [N] normal force above which contact begins
  double force_off_n = 30.0;             // [N] normal force below which contact ends (< force_on_n)
  int ticks_on = 2;                      // [ticks] consecutive ticks above force_on_n
  int ticks_off = 2;                     // [ticks] consecutive ticks below force_off_n
  double max_tick_s = 0.02;              // [s] a larger stamp gap (or <= 0) re-initialises
  double jacobian_damping_m2 = 1e-6;     // [m^2] lambda of eq (6)
  bool compensate_joint_damping = true;  // D u of eq (1) from the model's dof_damping
  bool operator==(const ContactEstimatorConfig&) const = default;
};

// Throws std::invalid_argument naming the field.
void Validate(const ContactEstimatorConfig& config);

enum class ContactEstimateStatus {
  kOk,             // observer updated
  kInitialized,    // first tick (after Configure, Reset or a stamp gap): quasi-static r
  kNotConfigured,  // Configure was not called; nothing computed
  kInvalidInput,   // non-finite torque or state: outputs kept, observer re-initialises next
};
const char* ToString(ContactEstimateStatus status);

struct ContactEstimate {
  std::array<Eigen::Vector3d, hal::kNumLegs> f_world_foot{};  // [N] ground force on the foot, eq (6)
  std::array<double, hal::kNumLegs> normal_force{};           // [N] n_i . f_i
  std::array<bool, hal::kNumLegs> contact{};                  // hysteresis flag
  std::array<bool, hal::kNumLegs> touched_down{};             // flag rose this tick
  std::array<bool, hal::kNumLegs> lifted_off{};               // flag fell this tick
  Eigen::Matrix<double, 6, 1> unexplained_base_wrench = Eigen::Matrix<double, 6, 1>::Zero();  // [N, N m] base rows
  model::Vector18 residual = model::Vector18::Zero();                                         // r of eq (5) [N, N m]
};

struct ContactEstimatorCounters {
  std::uint64_t updates = 0;
  std::uint64_t initializations = 0;  // kInitialized ticks (the first included)
  std::uint64_t invalid_inputs = 0;
  std::array<std::uint64_t, hal::kNumLegs> touchdowns{};
  std::array<std::uint64_t, hal::kNumLegs> liftoffs{};
};

class ContactEstimator {
 public:
  // Checks the config (std::invalid_argument) and finds the foot geoms "<leg>_foot"
  // of the model (std::runtime_error if one is missing). Zeroes the counters, then Reset.
  void Configure(const model::RobotModel& model, const ContactEstimatorConfig& config);
  // Forgets the observer state and the flags (the counters keep counting).
  // The next Update initialises. Real-time safe.
  void Reset();
  // Ground normal of a leg (world frame; normalised here). Ignored if not finite or
  // zero. Real-time safe. Default (0, 0, 1).
  void SetGroundNormal(int leg, const Eigen::Vector3d& n_world);

  // One control tick. Preconditions: `data` holds this tick's state, i.e.
  // model::SetState(model, data, base, q, qd) was called with the estimated base and
  // the q, qd of `state` (the estimator reads qpos / qvel from `data`); `model` is the
  // one given to Configure. Uses state.tau [N m] and state.stamp_ns [ns].
  // Runs mj_comVel, mj_crb and mj_rne on `data` (writes cvel, cdof_dot, qM; positions
  // and Jacobian inputs unchanged). Real-time safe.
  ContactEstimateStatus Update(const model::RobotModel& model, model::RobotData& data, const hal::RobotState& state);

  const ContactEstimate& estimate() const { return estimate_; }
  const std::array<bool, hal::kNumLegs>& contact() const { return estimate_.contact; }
  bool contact(int leg) const { return estimate_.contact[leg]; }
  const ContactEstimatorCounters& counters() const { return counters_; }
  const ContactEstimatorConfig& config() const { return config_; }

 private:
  using Matrix18 = Eigen::Matrix<double, model::kNv, model::kNv>;
  void UpdateFlags();

  ContactEstimatorConfig config_;
  bool configured_ = false;
  bool initialized_ = false;  // observer state valid
  bool flags_known_ = false;  // contact flags valid (false after Configure / Reset)
  std::array<int, hal::kNumLegs> foot_geom_{};
  std::array<double, hal::kNumLegs> foot_radius_{};
  std::array<Eigen::Vector3d, hal::kNumLegs> n_world_ground_{};
  // previous tick
  std::int64_t stamp_prev_ns_ = 0;
  Matrix18 M_prev_ = Matrix18::Zero();
  model::Vector18 u_prev_ = model::Vector18::Zero();
  model::Vector18 beta_prev_ = model::Vector18::Zero();
  // hysteresis
  std::array<int, hal::kNumLegs> ticks_above_{};
  std::array<int, hal::kNumLegs> ticks_below_{};
  ContactEstimate estimate_;
  ContactEstimatorCounters counters_;
};

}  // namespace stride::estimation
