// stride-sim benchmarks:
//  - the lock-step stand scenario end to end (both processes, the runner): simulated
//    seconds per wall second, without video (goal at least 20x real time); the loop
//    alone (from the sim's own summary, without process start-up) is reported too;
//  - one physics control period (4 substeps with the drive model), with ideal and with
//    realistic sensors (sim/sensors: recorded per substep, measured once per period);
//  - offscreen video: ms per 640x480 frame, render + MP4 encode.
#include <benchmark/benchmark.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "sim/depth_camera.h"
#include "sim/sim_world.h"
#include "sim/video_recorder.h"
#include "terrain_scenes/scene_generator.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace {

namespace fs = std::filesystem;

std::string ScratchDir(const std::string& name) {
  const fs::path dir = fs::path(STRIDE_BINARY_DIR) / "bench_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string FlatScene() {
  stride::scenes::SceneParams p;
  return stride::scenes::WriteScene(p, ScratchDir("flat_scene"),
                                    std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml");
}

void BM_LockstepStandScenario(benchmark::State& st) {
  const auto sc = stride::scenario::LoadScenario(std::string(STRIDE_SOURCE_DIR) + "/scenarios/stand.yaml");
  stride::runner::RunOptions o;
  o.results_dir = ScratchDir("stand");
  o.run_name = "bench";
  o.bin_dir = std::string(STRIDE_BINARY_DIR) + "/bin";
  o.source_dir = STRIDE_SOURCE_DIR;
  double simulated = 0, wall = 0, loop_wall = 0;
  for (auto _ : st) {
    const auto outcome = stride::runner::RunScenario(sc, o);
    if (!outcome.problem.empty()) {
      st.SkipWithError(outcome.problem.c_str());
      break;
    }
    const YAML::Node summary = YAML::LoadFile(outcome.run_dir + "/sim_summary.json");
    simulated += summary["sim_time_s"].as<double>();
    loop_wall += summary["wall_time_s"].as<double>();
    wall += outcome.wall_time_s;
  }
  st.counters["sim_s_per_wall_s"] = simulated / wall;
  st.counters["loop_sim_s_per_wall_s"] = simulated / loop_wall;
}
BENCHMARK(BM_LockstepStandScenario)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PhysicsControlPeriod(benchmark::State& st) {
  stride::sim::WorldOptions wo;
  stride::sim::SimWorld world(FlatScene(), wo);
  stride::scenario::InitialPose pose;
  world.SetInitialPose(pose);
  const auto command = stride::hal::MakeDampingCommand(1, 1, 2.0);
  for (auto _ : st) {
    benchmark::DoNotOptimize(world.Step(command, world.time()));
  }
  st.counters["substeps"] = wo.physics_substeps;
}
BENCHMARK(BM_PhysicsControlPeriod)->Unit(benchmark::kMicrosecond);

// one control period plus the published state: ideal (0) or realistic (1) sensors
void BM_ControlPeriodWithSensors(benchmark::State& st) {
  stride::sim::WorldOptions wo;
  if (st.range(0) == 1) wo.sensors.model = stride::scenario::SensorModel::kRealistic;
  stride::sim::SimWorld world(FlatScene(), wo);
  world.SetInitialPose(stride::scenario::InitialPose{});
  const auto command = stride::hal::MakeDampingCommand(1, 1, 2.0);
  stride::hal::RobotState state;
  for (auto _ : st) {
    benchmark::DoNotOptimize(world.Step(command, world.time()));
    world.FillMeasuredState(state);
    benchmark::DoNotOptimize(state);
  }
}
BENCHMARK(BM_ControlPeriodWithSensors)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// the robot 1 m before the 15 cm step, followed from the default view; the scene without
// (0) and with (1) the terrain's video look (terrain_scenes/terrain_look.h)
void BM_VideoFrame640x480(benchmark::State& st) {
  stride::scenes::SceneParams p;
  p.type = stride::scenes::TerrainType::kStep;
  p.step = {0.15, 1.0, 3.0, 2.0};
  const auto look = st.range(0) == 1 ? stride::scenes::VideoLook::kOn : stride::scenes::VideoLook::kOff;
  const std::string scene = stride::scenes::WriteScene(
      p, ScratchDir("video_scene"), std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml", look);
  stride::sim::WorldOptions wo;
  stride::sim::SimWorld world(scene, wo);
  stride::scenario::InitialPose pose;
  world.SetInitialPose(pose);
  stride::sim::VideoRecorder video(world.model(), world.data(), ScratchDir("video") + "/bench.mp4",
                                   stride::scenario::VideoOptions{});
  for (auto _ : st) video.Capture(world.model(), world.data());
  video.Finish();
}
BENCHMARK(BM_VideoFrame640x480)->Arg(0)->Arg(1)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();

// one depth frame per model, 424 x 240, robot standing 1 m before a step
void BM_DepthFrame(benchmark::State& st, stride::hal::DepthModel model) {
  stride::scenes::SceneParams p;
  p.type = stride::scenes::TerrainType::kStep;
  p.step = {0.15, 1.45, 3.0, 2.0};
  const std::string scene =
      stride::scenes::WriteScene(p, ScratchDir(std::string("depth_") + stride::hal::ToString(model)),
                                 std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml");
  stride::sim::WorldOptions wo;
  stride::sim::SimWorld world(scene, wo);
  world.SetInitialPose(stride::scenario::InitialPose{});
  stride::scenario::DepthCameraOptions options;
  options.model = model;
  stride::sim::DepthCamera camera(world.mutable_model(), options, 1);
  stride::hal::DepthFrameHeader header;
  std::vector<float> pixels;
  camera.Capture(world.model(), world.data(), header, pixels);  // warm-up (shader compile)
  for (auto _ : st) camera.Capture(world.model(), world.data(), header, pixels);
}
BENCHMARK_CAPTURE(BM_DepthFrame, ideal, stride::hal::DepthModel::kIdeal)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_DepthFrame, stereo_noise, stride::hal::DepthModel::kStereoNoise)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DepthFrame, sgbm, stride::hal::DepthModel::kSgbm)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
