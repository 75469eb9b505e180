// stride-sim: the MuJoCo testbench process. Loads a generated terrain scene with
// the robot, serves the HAL over shared memory and steps the physics.
#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "config/strict_yaml.h"
#include "sim/sim_loop.h"

// MuJoCo's warnings go to stderr (the process log), not to MUJOCO_LOG.TXT in the cwd
void MujocoWarning(const char* message) {
  std::fprintf(stderr, "stride-sim: MuJoCo warning: %s\n", message);
}

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  CLI::App app{"stride-sim: MuJoCo simulation of ANYmal on terrain, serving the HAL"};
  std::string scenario_path;
  stride::sim::SimRunOptions options;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--scene", options.scene_path, "generated scene MJCF (stride scene ...)")->required();
  app.add_option("--shm", options.shm_name, "shared-memory name, e.g. /stride-1234")->required();
  app.add_option("--out", options.out_dir, "output folder for log, summary and video")->required();
  app.add_flag("--video", options.video, "record an offscreen MP4 of a camera following the robot");
  CLI11_PARSE(app, argc, argv);
  try {
    options.scenario = stride::scenario::LoadScenario(scenario_path);
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-sim: %s\n", e.what());
    return stride::sim::kExitBadInput;
  }
  try {
    return stride::sim::RunSimulation(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-sim: %s\n", e.what());
    return stride::sim::kExitFailure;
  }
}
