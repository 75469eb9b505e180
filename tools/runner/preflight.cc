#include "tools/runner/preflight.h"

#include <algorithm>
#include <filesystem>

#include "app/controller_config.h"
#include "app/controller_runtime.h"
#include "command/command_timeline.h"
#include "config/strict_yaml.h"
#include "hal/ethercat/bus_config.h"
#include "model/robot_model.h"
#include "sim/robot_model_check.h"

namespace stride::runner {

void PreflightScenario(const scenario::Scenario& sc, const std::string& source_dir) {
  // controller_config may be absolute; otherwise it is relative to the source root
  const app::ControllerConfig controller =
      app::LoadControllerConfig((std::filesystem::path(source_dir) / sc.controller_config).string());
  // the scenario file once more, for the locations of the keys checked here
  const config::StrictMap root(config::LoadYamlFile(sc.file), sc.file, "");

  const model::RobotModel model(source_dir + "/" + controller.model);
  const std::vector<std::string> keyframes = model.KeyframeNames();
  if (std::find(keyframes.begin(), keyframes.end(), sc.initial.keyframe) == keyframes.end()) {
    std::string known;
    for (const auto& k : keyframes) known += (known.empty() ? "" : ", ") + k;
    root.Map("initial").Fail("keyframe", "'initial.keyframe' '" + sc.initial.keyframe + "' is not a keyframe of " +
                                             controller.model + " (known: " + known + ")");
  }

  // a robot model of the simulator's own (model mismatch): present, loadable, complete
  if (!sc.sim.perturbations.robot_model.empty()) {
    const std::string& robot = sc.sim.perturbations.robot_model;
    const config::StrictMap perturbations = root.Map("sim").Map("perturbations");
    if (!std::filesystem::is_regular_file(std::filesystem::path(source_dir) / robot)) {
      perturbations.Fail("robot_model", "'sim.perturbations.robot_model' " + robot + " is not a file in " + source_dir);
    }
    const std::string problem = sim::CheckSimRobotModel(source_dir + "/" + robot, sc.initial.keyframe);
    if (!problem.empty()) perturbations.Fail("robot_model", "'sim.perturbations.robot_model': " + problem);
  }

  const command::CommandLimits limits = app::CommandLimitsOf(controller.locomotion);
  command::ReadCommandTimeline(root, "commands", &limits);

  // every file the controller reads at start (gaits, motion, footholds, swing, WBC, contact,
  // perception, EKF), read as stride-controller --check-config reads them: a bad one is
  // found here, not by a controller that exits at t = 0 of a run already written
  app::CheckControllerConfiguration(controller, model, source_dir, command::CommandTimeline{});
}

void PreflightEthercat(const scenario::Scenario& sc, const std::string& source_dir,
                       const std::string& bus_config_path) {
  hal::ethercat::LoadBusConfig(bus_config_path);
  const app::ControllerConfig controller =
      app::LoadControllerConfig((std::filesystem::path(source_dir) / sc.controller_config).string());
  if (controller.estimation.estimator == "ekf") return;
  const std::string why = "--hal ethercat: the controller config " + sc.controller_config +
                          " estimates the base from the simulator's ground truth (estimation.estimator: " +
                          controller.estimation.estimator +
                          "), which never crosses the bus; give the scenario a config with the EKF, e.g. "
                          "the default 'controller_config: config/controller/default.yaml'";
  const config::StrictMap root(config::LoadYamlFile(sc.file), sc.file, "");
  if (root.Has("controller_config")) root.Fail("controller_config", why);
  throw config::ConfigError(sc.file + ": " + why + " (the default is config/controller/default.yaml)");
}

}  // namespace stride::runner
