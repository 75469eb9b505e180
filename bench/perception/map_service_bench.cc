// The map in the walking loop (issue 11): MapTerrainQuery costs on the processed default
// map of a 15 cm step as the front camera sees it (stereo_noise), the snapshot publish,
// and a depth frame's way to a published snapshot (fuse + process + publish), inline and
// through the perception thread. Goal: frame to snapshot < 10 ms.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "app/map_service.h"
#include "app/map_terrain_query.h"
#include "app/perception_pipeline.h"
#include "app/perception_worker.h"
#include "perception/perception_config.h"
#include "sim/depth_models/stereo_noise.h"
#include "test_support/ground_camera.h"

namespace stride::app {
namespace {

namespace ground_camera = ::stride::testing::ground_camera;

const hal::PinholeIntrinsics kFront = ground_camera::FrontIntrinsics();
constexpr double kBaseHeight = 0.559;  // [m] ANYmal standing

// planar depth of a floor with a 15 cm step whose face is x = 1, with stereo noise
std::vector<float> StepDepth() {
  Eigen::Isometry3d T = ground_camera::FrontCameraInBase();
  T.translation().z() += kBaseHeight;
  const std::vector<float> ideal = ground_camera::StepDepth(T, kFront);
  std::vector<float> noisy(ideal.size());
  depth::ApplyStereoNoise({}, kFront, {ideal.data(), kFront.width, kFront.height, kFront.width},
                          {noisy.data(), kFront.width, kFront.height, kFront.width}, 0);
  return noisy;
}

// the shipped perception configuration on the robot model, standing at the origin
struct Perception {
  Perception()
      : model(std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml"),
        config(perception::LoadPerceptionConfigFile(std::string(STRIDE_SOURCE_DIR) +
                                                    "/config/perception/perception.yaml")),
        pipeline(config, /*process_every_n_frames=*/1, /*forward_offset_m=*/0.7, model),
        depth(StepDepth()),
        header(ground_camera::FrontCameraHeader()),
        q(model.KeyframeJoints("stand")) {
    base.p_world_base = {0.0, 0.0, kBaseHeight};
    maps.Configure(pipeline.processor());
  }
  void Fuse(int frames) {
    for (int k = 0; k < frames; ++k) {
      header.stamp_ns += 66'666'667;
      pipeline.OnDepthFrame(header, depth.data(), Estimate());
    }
  }
  estimation::TimedEstimate Estimate() const {
    estimation::TimedEstimate e;
    e.stamp_ns = header.stamp_ns;
    e.base = base;
    e.q = q;
    return e;
  }
  model::RobotModel model;
  perception::PerceptionConfig config;
  PerceptionPipeline pipeline;
  MapService maps;
  std::vector<float> depth;
  hal::DepthFrameHeader header;
  model::BaseState base;
  model::Vector12 q;
};

// the processed map of the step after a few frames, published once
Perception& StepMap() {
  static Perception* p = [] {
    auto* s = new Perception;
    s->Fuse(5);
    s->maps.Publish(s->pipeline.processor().layers(), s->pipeline.last_process_status(),
                    s->pipeline.map().last_timestamp());
    return s;
  }();
  return *p;
}

const MapSnapshot& StepSnapshot() {
  static const MapSnapshot* s = StepMap().maps.planner().Acquire();
  return *s;
}

// foothold-like points 0.5-1.5 m ahead, +-0.4 m lateral
std::vector<Eigen::Vector2d> Points(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.5, 1.5), uy(-0.4, 0.4);
  std::vector<Eigen::Vector2d> p(n);
  for (auto& x : p) x = {ux(rng), uy(rng)};
  return p;
}

void BM_MapQuerySample(benchmark::State& state) {
  const MapTerrainQuery q(StepSnapshot());
  const std::vector<Eigen::Vector2d> points = Points(1024, 1);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.Sample(points[k++ & 1023]));
  }
}
BENCHMARK(BM_MapQuerySample);

// from a foothold before the step towards 0.5 m further, across the edge
void BM_MapQueryClosestUnsafe(benchmark::State& state) {
  const MapTerrainQuery q(StepSnapshot());
  std::vector<Eigen::Vector2d> starts = Points(1024, 2);
  for (auto& p : starts) p.x() = 0.6 + 0.3 * (p.x() - 0.5);
  size_t k = 0, found = 0, calls = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& a = starts[k++ & 1023];
    const foothold::UnsafeCellQuery r = q.ClosestUnsafe(a, a + Eigen::Vector2d(0.5, 0.05));
    found += r.found;
    ++calls;
    benchmark::DoNotOptimize(r);
  }
  state.counters["found_fraction"] = calls ? static_cast<double>(found) / calls : 0.0;
}
BENCHMARK(BM_MapQueryClosestUnsafe);

// a swing path (length range(0) cm, 30 deg to x) across the edge, corridor range(1) cm
void BM_MapQueryMaxHeightAlong(benchmark::State& state) {
  const MapTerrainQuery q(StepSnapshot());
  const double length = state.range(0) * 0.01, radius = state.range(1) * 0.01;
  const Eigen::Vector2d d = length * Eigen::Vector2d(std::cos(M_PI / 6), std::sin(M_PI / 6));
  std::vector<Eigen::Vector2d> starts = Points(1024, 3);
  for (auto& p : starts) p.x() = 0.7 + 0.2 * (p.x() - 0.5);
  size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& a = starts[k++ & 1023];
    benchmark::DoNotOptimize(q.MaxHeightAlong(a, a + d, radius));
  }
}
BENCHMARK(BM_MapQueryMaxHeightAlong)->Args({30, 5})->Args({50, 10});

// copying the default 3 x 3 m, 2 cm layers into both readers' slots
void BM_MapSnapshotPublish(benchmark::State& state) {
  Perception& p = StepMap();
  const perception::SubmapLayers& layers = p.pipeline.processor().layers();
  MapService service;
  service.Configure(p.pipeline.processor());
  for (auto _ : state) {
    benchmark::DoNotOptimize(service.Publish(layers, {}, 0.0));
  }
  state.counters["cells"] = layers.size_x * layers.size_y;
}
BENCHMARK(BM_MapSnapshotPublish)->Unit(benchmark::kMicrosecond);

// one frame fused, the map processed and published, in the calling thread
void BM_FrameToSnapshotInline(benchmark::State& state) {
  Perception p;
  p.Fuse(3);
  PerceptionWorker worker(p.pipeline, p.maps);
  for (auto _ : state) {
    DepthJob& job = worker.frame();
    p.header.stamp_ns += 66'666'667;
    job.header = p.header;
    std::copy(p.depth.begin(), p.depth.end(), job.pixels.begin());
    job.estimate = p.Estimate();
    worker.Submit();
  }
  state.counters["snapshots"] = static_cast<double>(worker.stats().snapshots_published);
}
BENCHMARK(BM_FrameToSnapshotInline)->Unit(benchmark::kMillisecond);

// through the perception thread: Submit() in this thread to the snapshot arriving at a
// reader here (includes the thread's wake-up)
void BM_FrameToSnapshotThreaded(benchmark::State& state) {
  Perception p;
  p.Fuse(3);
  PerceptionWorker worker(p.pipeline, p.maps);
  worker.Start();
  MapReader& reader = p.maps.control();
  std::uint64_t last = 0;
  for (auto _ : state) {
    DepthJob& job = worker.frame();
    p.header.stamp_ns += 66'666'667;
    job.header = p.header;
    std::copy(p.depth.begin(), p.depth.end(), job.pixels.begin());
    job.estimate = p.Estimate();
    const auto t0 = std::chrono::steady_clock::now();
    worker.Submit();
    const MapSnapshot* s = nullptr;
    while (!(s = reader.Acquire()) || s->sequence == last) std::this_thread::yield();
    last = s->sequence;
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  worker.Stop();
  state.counters["dropped_busy"] = static_cast<double>(worker.stats().frames_dropped_busy);
}
BENCHMARK(BM_FrameToSnapshotThreaded)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stride::app
