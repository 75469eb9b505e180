// stride-sim: the MuJoCo testbench process. Loads a generated terrain scene with
// the robot, serves the HAL over shared memory (sim_loop.h) or the robot's drives and
// IMU as EtherCAT slaves on a network interface (--ethercat IF --bus-config FILE,
// ethercat_loop.h; needs CAP_NET_RAW), and steps the physics.
#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "config/strict_yaml.h"
#include "hal/ethercat/bus_config.h"
#include "sim/sim_loop.h"

// MuJoCo's warnings go to stderr (the process log), not to MUJOCO_LOG.TXT in the cwd
void MujocoWarning(const char* message) { std::fprintf(stderr, "stride-sim: MuJoCo warning: %s\n", message); }

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  CLI::App app{"stride-sim: MuJoCo simulation of ANYmal on terrain, serving the HAL"};
  std::string scenario_path, bus_config_path;
  stride::sim::SimRunOptions options;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--scene", options.scene_path, "generated scene MJCF (stride scene ...)")->required();
  app.add_option("--shm", options.shm_name,
                 "shared-memory name, e.g. /stride-1234 (with --ethercat: the observer's state, the depth "
                 "frames and the end of the session)")
      ->required();
  app.add_option("--out", options.out_dir, "output folder for log, summary and video")->required();
  app.add_flag("--video", options.video, "record an offscreen MP4 of a camera following the robot");
  app.add_option("--ethercat", options.ethercat_interface,
                 "serve the drives and the IMU as EtherCAT slaves on this network interface (needs CAP_NET_RAW "
                 "and --bus-config)");
  app.add_option("--bus-config", bus_config_path,
                 "with --ethercat: the bus the slaves form (config/ethercat/anymal_bus.yaml), as the "
                 "controller's --bus-config");
  CLI11_PARSE(app, argc, argv);
  if (options.ethercat_interface.empty() != bus_config_path.empty()) {
    std::fprintf(stderr, "stride-sim: --ethercat IFNAME and --bus-config FILE go together\n");
    return stride::sim::kExitBadInput;
  }
  try {
    options.scenario = stride::scenario::LoadScenario(scenario_path);
    if (!bus_config_path.empty()) options.bus_config = stride::hal::ethercat::LoadBusConfig(bus_config_path);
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
