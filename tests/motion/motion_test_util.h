// Shared helpers of the motion tests.
#pragma once

#include <string>

#include "gait/gait_pattern.h"
#include "motion/motion_config.h"
#include "motion/motion_problem.h"
#include "test_support/synthetic_motion_inputs.h"

namespace stride::motion::testing {

inline std::string SourcePath(const std::string& rel) { return std::string(STRIDE_SOURCE_DIR) + "/" + rel; }
inline MotionConfig DefaultConfig() { return LoadMotionConfig(SourcePath("config/motion/motion_optimizer.yaml")); }
inline gait::GaitPattern Gait(const std::string& name) {
  return gait::LoadGaitPattern(SourcePath("config/gaits/" + name + ".yaml"));
}

// The six configurations of thesis Table 6.2.
struct TableColumn {
  const char* name;
  DofSet dofs;
  bool kinematic;
  Vector6d weights;
};
inline std::vector<TableColumn> TableColumns() {
  Vector6d z, zpr, all;
  z << 0, 0, 1, 0, 0, 0;
  zpr << 0, 0, 1, 0, 1, 1;
  all.setOnes();
  return {{"xy", DofSet::kXy, false, all},
          {"xyz", DofSet::kXyz, false, all},
          {"all", DofSet::kAll, false, all},
          {"all+kin z", DofSet::kAll, true, z},
          {"all+kin z,pitch,roll", DofSet::kAll, true, zpr},
          {"all+kin all", DofSet::kAll, true, all}};
}
inline MotionConfig ColumnConfig(const TableColumn& c) {
  MotionConfig cfg = DefaultConfig();
  cfg.dofs = c.dofs;
  cfg.kinematic_constraints = c.kinematic;
  cfg.kinematic_weights = c.weights;
  return cfg;
}
inline const std::vector<std::string>& GaitNames() {
  static const std::vector<std::string> names = {"static_walk", "static_walk_no_stance", "trot", "flying_trot", "pace",
                                                 "flying_pace", "dynamic_lateral_walk"};
  return names;
}
inline bool IsFlying(const std::string& g) { return g.rfind("flying", 0) == 0; }

}  // namespace stride::motion::testing
