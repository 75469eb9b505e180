// Base state estimation behind one interface. For now the simulator's ground truth
// (flagged as such in the HAL state); a proprioceptive filter replaces it later
// without touching its users. Real-time safe: Update does not allocate or throw.
#pragma once

#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::estimation {

enum class EstimateStatus { kOk, kUnavailable };

class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  virtual EstimateStatus Update(const hal::RobotState& state, model::BaseState& base) = 0;
};

// Copies the simulator's ground truth; kUnavailable when the state carries none
// (on the robot), so it can never be used there by mistake.
class GroundTruthEstimator final : public StateEstimator {
 public:
  EstimateStatus Update(const hal::RobotState& state, model::BaseState& base) override;
};

}  // namespace stride::estimation
