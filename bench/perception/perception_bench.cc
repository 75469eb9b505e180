// Perception hot paths: fusion of one 424x240 frame, full processing of the default
// map, the stereo_noise model and SGBM per frame, the unsafe-cell search (the map
// snapshot, its terrain queries and the perception thread: map_service_bench.cc).
// Goals (issue 5, single thread): fusion < 3 ms, processing < 5 ms, stereo_noise
// rendering < 15 ms per frame (the model alone is benchmarked here).
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "perception/elevation_map.h"
#include "perception/map_processing.h"
#include "sim/depth_models/sgbm.h"
#include "sim/depth_models/stereo_noise.h"
#include "test_support/ground_camera.h"

namespace stride::perception {
namespace {

namespace ground_camera = ::stride::testing::ground_camera;
using ground_camera::StepDepth;

const hal::PinholeIntrinsics kFront = ground_camera::FrontIntrinsics();

// ANYmal front camera pose for a base standing at the origin (optical frame)
Eigen::Isometry3d FrontCamera() {
  Eigen::Isometry3d T = ground_camera::FrontCameraInBase();
  T.translation().z() += 0.559;
  return T;
}

// a camera 3.2 m above the origin looking straight down: it sees the whole 3 x 3 m map
Eigen::Isometry3d TopCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) << 0.0, -1.0, 0.0;
  T.linear().col(1) << -1.0, 0.0, 0.0;
  T.linear().col(2) << 0.0, 0.0, -1.0;
  T.translation() << 0.0, 0.0, 3.2;
  return T;
}

DepthFrameInput Input(const std::vector<float>& d, const Eigen::Isometry3d& T) {
  DepthFrameInput in;
  in.depth = {d.data(), kFront.width, kFront.height, kFront.width};
  in.intrinsics = kFront;
  in.camera.T_odom_camera = T;
  in.camera.covariance.diagonal() << 1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5;
  return in;
}

void BM_FuseFrame(benchmark::State& state) {
  const bool noise = state.range(0) != 0;
  std::vector<float> depth = StepDepth(FrontCamera(), kFront);
  if (noise) {
    std::vector<float> ideal = depth;
    depth::ApplyStereoNoise({}, kFront, {ideal.data(), 424, 240, 424}, {depth.data(), 424, 240, 424}, 0);
  }
  std::vector<BodyCapsule> legs(4, BodyCapsule{{0.3, 0.2, 0.0}, {0.3, 0.2, 0.5}, 0.04});
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  DepthFrameInput in = Input(depth, FrontCamera());
  in.body_capsules = legs;
  for (auto _ : state) {
    FuseStatus st = map.Fuse(in);
    benchmark::DoNotOptimize(st);
  }
  state.SetLabel(noise ? "stereo_noise frame, 4 leg capsules" : "ideal frame, 4 leg capsules");
}
BENCHMARK(BM_FuseFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_FuseFrameVisibilityCleanup(benchmark::State& state) {
  const std::vector<float> depth = StepDepth(FrontCamera(), kFront);
  ElevationMapConfig config;
  config.visibility_cleanup = true;
  ElevationMap map;
  map.Configure(config);
  const DepthFrameInput in = Input(depth, FrontCamera());
  for (auto _ : state) benchmark::DoNotOptimize(map.Fuse(in));
}
BENCHMARK(BM_FuseFrameVisibilityCleanup)->Unit(benchmark::kMillisecond);

// processing of the default 3 x 3 m, 2 cm map: range 0 = as seen by the front camera
// (about 12 % observed, the rest holes), 1 = fully observed (worst case for features)
void BM_ProcessDefaultMap(benchmark::State& state) {
  const bool full = state.range(0) != 0;
  const Eigen::Isometry3d T = full ? TopCamera() : FrontCamera();
  const std::vector<float> ideal = StepDepth(T, kFront);
  std::vector<float> depth(ideal.size());
  depth::ApplyStereoNoise({}, kFront, {ideal.data(), 424, 240, 424}, {depth.data(), 424, 240, 424}, 0);
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  map.Fuse(Input(depth, T));
  MapProcessor proc;
  proc.Configure(MapProcessingConfig{}, ElevationMapConfig{});
  ProcessStatus st;
  for (auto _ : state) {
    st = proc.Process(map, Eigen::Vector2d::Zero());
    benchmark::DoNotOptimize(st);
  }
  state.counters["observed"] = st.observed;
  state.counters["filled"] = st.filled;
}
BENCHMARK(BM_ProcessDefaultMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_UnsafeSearch(benchmark::State& state) {
  const std::vector<float> depth = StepDepth(FrontCamera(), kFront);
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  map.Fuse(Input(depth, FrontCamera()));
  MapProcessor proc;
  proc.Configure(MapProcessingConfig{}, ElevationMapConfig{});
  proc.Process(map, Eigen::Vector2d::Zero());
  for (auto _ : state) {
    benchmark::DoNotOptimize(proc.FindClosestUnsafe({0.8, 0.1}, {1.3, 0.0}));
  }
}
BENCHMARK(BM_UnsafeSearch)->Unit(benchmark::kMicrosecond);

void BM_StereoNoiseModel(benchmark::State& state) {
  const std::vector<float> ideal = StepDepth(FrontCamera(), kFront);
  std::vector<float> out(ideal.size());
  std::uint64_t frame = 0;
  for (auto _ : state) {
    depth::ApplyStereoNoise({}, kFront, {ideal.data(), 424, 240, 424}, {out.data(), 424, 240, 424}, frame++);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_StereoNoiseModel)->Unit(benchmark::kMillisecond);

void BM_SgbmDepth(benchmark::State& state) {
  cv::Mat left(240, 424, CV_8U), right;
  cv::randu(left, 0, 255);
  cv::GaussianBlur(left, left, cv::Size(0, 0), 1.0);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -12, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size());
  for (auto _ : state) {
    cv::Mat depth = depth::ComputeSgbmDepth({}, kFront, 0.05, left, right);
    benchmark::DoNotOptimize(depth.data);
  }
}
BENCHMARK(BM_SgbmDepth)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stride::perception

BENCHMARK_MAIN();
