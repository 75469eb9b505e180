// bench_foothold: foothold optimization time (thesis Table 6.1 layout).
//
// 140 samples of FootholdGenerator::Compute (virtual plane, LIP footholds, terrain
// correction, 8-variable QP with 4 x 8 polygon rows) along a deterministic trot-like
// approach to a 15 cm step edge, each sample timed on its own (steady_clock), reported
// as average / minimum / maximum (per-sample median of 5 rounds) beside the thesis numbers;
// "inverted pendulum" runs without terrain, "terrain optimized" with a rasterised step (2 cm cells,
// cell-by-cell search along every leg's segment). Then Google Benchmark's steady-state numbers.
//   bench_foothold [--table_out=path.md] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "foothold/foothold_generator.h"
#include "foothold/step_edge_terrain.h"

namespace {

using stride::foothold::FootholdConfig;
using stride::foothold::FootholdGenerator;
using stride::foothold::FootholdInput;
using stride::foothold::FootholdOutput;
using stride::foothold::TerrainCorrection;
using stride::foothold::TerrainQuery;

constexpr int kSamples = 140;
constexpr std::array<double, 4> kSx = {1, 1, -1, -1};
constexpr std::array<double, 4> kSy = {1, -1, 1, -1};
constexpr double kEdgeX = 1.0;  // [m] world x of the step edge

// Sample k of an approach at about 0.8 m/s: base advances 1.2 cm per sample, feet step
// every 20 samples (trot pairs alternate), velocity error and yaw rate vary.
FootholdInput Sample(int k) {
  FootholdInput in;
  const double x = 0.012 * k;
  const double yaw_rate = 0.2 * std::sin(0.07 * k);
  in.p_world_base = {x, 0.01 * std::sin(0.05 * k), 0.55};
  in.v_world_base_desired = {0.8, 0.05 * std::sin(0.03 * k), 0};
  in.v_world_base = in.v_world_base_desired + Eigen::Vector3d(0.08 * std::sin(0.11 * k), 0.05 * std::cos(0.13 * k), 0);
  in.omega_world_base_desired = {0, 0, yaw_rate};
  for (int i = 0; i < 4; ++i) {
    const bool pair_a = (i == 0 || i == 3);
    const int phase = (k + (pair_a ? 0 : 10)) % 20;
    // feet stay where they landed; they land 0.12 m ahead of the base-relative default
    const double landed_x = x - 0.012 * phase + 0.12;
    in.p_world_foot_previous[i] = {landed_x + kSx[i] * 0.38, kSy[i] * 0.30, 0.0};
    in.p_world_hip[i] = {x + kSx[i] * 0.36, in.p_world_base.y() + kSy[i] * 0.19, 0.55};
    in.stance_duration_s[i] = 0.4;
  }
  return in;
}

struct Stats {
  double avg_ms = 0, min_ms = 0, max_ms = 0;
  int corrected = 0;      // samples with at least one corrected leg
  int step_over = 0;      // samples with at least one step-over
  int avoided = 0;        // samples with at least one Gaussian avoidance
  double raw_max_ms = 0;  // worst single timing over all rounds
};

// Each round replays the 140 samples on a fresh generator (same warm-up); a sample's
// time is its median over the rounds (robust to preemption on the shared machine); the
// raw worst single time over all rounds is kept as well.
constexpr int kRounds = 5;

Stats Run(const TerrainQuery* terrain) {
  std::vector<std::array<double, kRounds>> ms(kSamples);
  Stats s;
  for (int round = 0; round < kRounds; ++round) {
    FootholdGenerator generator;
    generator.Configure(FootholdConfig{});
    FootholdOutput out;
    generator.Compute(Sample(0), terrain, &out);  // warm the caches once
    generator.Reset();
    for (int k = 0; k < kSamples; ++k) {
      const FootholdInput in = Sample(k);
      const auto t0 = std::chrono::steady_clock::now();
      generator.Compute(in, terrain, &out);
      const auto t1 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(out);
      ms[k][round] = std::chrono::duration<double, std::milli>(t1 - t0).count();
      s.raw_max_ms = std::max(s.raw_max_ms, ms[k][round]);
      if (round > 0) continue;
      bool any = false, over = false, avoid = false;
      for (const auto& leg : out.legs) {
        any = any || leg.correction != TerrainCorrection::kNone;
        over = over || leg.correction == TerrainCorrection::kStepOver;
        avoid = avoid || leg.correction == TerrainCorrection::kEdgeAvoidance;
      }
      s.corrected += any;
      s.step_over += over;
      s.avoided += avoid;
    }
  }
  double sum = 0;
  s.min_ms = INFINITY;
  for (auto& rounds : ms) {
    std::sort(rounds.begin(), rounds.end());
    const double median = rounds[kRounds / 2];
    sum += median;
    s.min_ms = std::min(s.min_ms, median);
    s.max_ms = std::max(s.max_ms, median);
  }
  s.avg_ms = sum / kSamples;
  return s;
}

const stride::foothold::testing::GridStepTerrain& Terrain() {
  static const stride::foothold::testing::GridStepTerrain terrain(kEdgeX, 0.04, 0.15, 0.02, 250);
  return terrain;
}

std::string Table() {
  const Stats lip = Run(nullptr);
  const Stats terr = Run(&Terrain());
  char buf[2048];
  std::snprintf(buf, sizeof(buf),
                "# bench_foothold: foothold optimization time (thesis Table 6.1 layout)\n\n"
                "%d samples, each one FootholdGenerator::Compute (plane fit, LIP eq 3.1-3.3, terrain "
                "correction eq 3.4-3.6 through the TerrainQuery, foothold QP eq 3.7-3.9 with 8 variables "
                "and 32 polygon rows on the dense Goldfarb-Idnani solver), timed singly with "
                "steady_clock. Trot-like approach at 0.8 m/s to a 15 cm step edge; the terrain "
                "variant searches a rasterised step (2 cm cells, 8 cm unsafe band) cell by cell "
                "along every leg's segment. Each sample is timed in %d rounds (fresh generator each "
                "round); avg/min/max are over the per-sample medians, 'raw max' is the worst single "
                "timing of all rounds (includes preemption on the shared 2-core machine). Times in "
                "ms.\n\n"
                "| foothold generator | avg | min | max | raw max | thesis avg | thesis min | "
                "thesis max | x thesis (avg) | goal avg < 0.01, max < 0.1 |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n"
                "| inverted pendulum | %.4f | %.4f | %.4f | %.4f | 0.0560 | 0.0127 | 0.3406 | %.0fx | %s |\n"
                "| terrain optimized | %.4f | %.4f | %.4f | %.4f | 0.09034 | 0.0125 | 1.3136 | %.0fx | %s "
                "|\n\n"
                "Terrain variant: %d of %d samples corrected at least one leg, %d used the step-over "
                "rule (eq 3.6), %d the Gaussian avoidance (eq 3.5).\n",
                kSamples, kRounds, lip.avg_ms, lip.min_ms, lip.max_ms, lip.raw_max_ms, 0.0560 / lip.avg_ms,
                (lip.avg_ms < 0.01 && lip.max_ms < 0.1) ? "met" : "NOT met", terr.avg_ms, terr.min_ms, terr.max_ms,
                terr.raw_max_ms, 0.09034 / terr.avg_ms, (terr.avg_ms < 0.01 && terr.max_ms < 0.1) ? "met" : "NOT met",
                terr.corrected, kSamples, terr.step_over, terr.avoided);
  return buf;
}

void BM_FootholdLip(benchmark::State& state) {
  FootholdGenerator generator;
  generator.Configure(FootholdConfig{});
  std::vector<FootholdInput> inputs;
  for (int k = 0; k < kSamples; ++k) inputs.push_back(Sample(k));
  FootholdOutput out;
  int k = 0;
  for (auto _ : state) {
    generator.Compute(inputs[k], nullptr, &out);
    benchmark::DoNotOptimize(out);
    k = (k + 1) % kSamples;
  }
}
BENCHMARK(BM_FootholdLip)->Unit(benchmark::kMicrosecond);

void BM_FootholdTerrain(benchmark::State& state) {
  FootholdGenerator generator;
  generator.Configure(FootholdConfig{});
  std::vector<FootholdInput> inputs;
  for (int k = 0; k < kSamples; ++k) inputs.push_back(Sample(k));
  FootholdOutput out;
  int k = 0;
  for (auto _ : state) {
    generator.Compute(inputs[k], &Terrain(), &out);
    benchmark::DoNotOptimize(out);
    k = (k + 1) % kSamples;
  }
}
BENCHMARK(BM_FootholdTerrain)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  std::string table_out;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--table_out=", 12) == 0) {
      table_out = argv[i] + 12;
    } else {
      rest.push_back(argv[i]);
    }
  }
  const std::string table = Table();
  std::fputs(table.c_str(), stdout);
  if (!table_out.empty()) {
    if (FILE* f = std::fopen(table_out.c_str(), "w")) {
      std::fputs(table.c_str(), f);
      std::fclose(f);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
