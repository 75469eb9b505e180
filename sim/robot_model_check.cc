#include "sim/robot_model_check.h"

#include <mujoco/mujoco.h>

#include <memory>

#include "hal/robot_types.h"

namespace stride::sim {

std::string CheckSimRobotModel(const std::string& path, const std::string& keyframe) {
  char error[1000] = "";
  std::unique_ptr<mjModel, void (*)(mjModel*)> model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)),
                                                     mj_deleteModel);
  if (!model) return path + ": MuJoCo could not load it: " + error;
  const mjModel* m = model.get();
  const auto missing = [&path](const std::string& what) { return path + ": the robot model has no " + what; };
  const int base = mj_name2id(m, mjOBJ_BODY, "base");
  if (base < 0) return missing("body 'base'");
  if (m->body_jntnum[base] != 1 || m->jnt_type[m->body_jntadr[base]] != mjJNT_FREE) {
    return missing("free joint on the body 'base'");
  }
  for (const char* name : hal::kJointNames) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, name);
    if (joint < 0 || m->jnt_type[joint] != mjJNT_HINGE) return missing(std::string("hinge joint '") + name + "'");
  }
  for (const char* leg : hal::kLegNames) {
    const std::string foot = std::string(leg) + "_foot";
    if (mj_name2id(m, mjOBJ_GEOM, foot.c_str()) < 0) return missing("geom '" + foot + "'");
  }
  for (const char* sensor : {"imu_acc", "imu_gyro", "imu_quat"}) {
    if (mj_name2id(m, mjOBJ_SENSOR, sensor) < 0) return missing(std::string("sensor '") + sensor + "'");
  }
  if (mj_name2id(m, mjOBJ_KEY, keyframe.c_str()) < 0) return missing("keyframe '" + keyframe + "'");
  return "";
}

}  // namespace stride::sim
