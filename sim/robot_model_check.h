// What stride-sim needs of a robot MJCF (the file a scene includes, e.g. a
// `sim.perturbations.robot_model`): a body `base` with a free joint, the 12 hinge joints
// of hal::kJointNames, the foot geoms `<leg>_foot`, the IMU sensors imu_acc, imu_gyro and
// imu_quat, and the scenario's start keyframe. Actuators are not needed (sim_world.h).
// For the runner's preflight: a bad file is found before a run folder is written.
#pragma once

#include <string>

namespace stride::sim {

// Loads `mjcf_path` alone with MuJoCo. Returns "" when it has everything above, else
// one sentence naming the file and the first thing missing (or MuJoCo's load error).
std::string CheckSimRobotModel(const std::string& mjcf_path, const std::string& keyframe);

}  // namespace stride::sim
