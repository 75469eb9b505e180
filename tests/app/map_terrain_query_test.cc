// MapTerrainQuery on synthetic snapshots (a slope, a step, a block, holes) with the
// true geometry as the oracle, an independent brute-force corridor oracle, bad input,
// and the real-time contract (no allocation).
#include "app/map_terrain_query.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "app/synthetic_map.h"
#include "test_support/malloc_counter.h"

namespace stride::app {
namespace {

using testing::FillSnapshot;
using testing::SyntheticTerrain;

constexpr double kRes = 0.02;
// 100 x 100 cells: x in [0.2, 2.2), y in [-1, 1)
constexpr int kMinX = 10, kMinY = -50, kSize = 100;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Slope(double x, double y) { return 0.3 * x - 0.1 * y + 0.05; }
const Eigen::Vector3d kSlopeNormal = Eigen::Vector3d(-0.3, 0.1, 1.0).normalized();

MapSnapshot SlopeSnapshot(std::function<bool(double, double)> hole = [](double, double) { return false; }) {
  SyntheticTerrain t;
  t.height = Slope;
  t.normal = [](double, double) { return kSlopeNormal; };
  t.hole = std::move(hole);
  MapSnapshot s;
  FillSnapshot(t, kMinX, kMinY, kSize, kSize, kRes, &s);
  return s;
}

// a 15 cm step up at x = 1; cells within 3 cm of the edge are unsafe
constexpr double kEdgeX = 1.0, kStep = 0.15;
double Step(double x, double) { return x >= kEdgeX ? kStep : 0.0; }
MapSnapshot StepSnapshot() {
  SyntheticTerrain t;
  t.height = Step;
  t.unsafe = [](double x, double) { return std::abs(x - kEdgeX) <= 0.03 + 1e-9; };
  MapSnapshot s;
  FillSnapshot(t, kMinX, kMinY, kSize, kSize, kRes, &s);
  return s;
}

// flat floor with a 10 cm block on x in [1.0, 1.2), y in [0.0, 0.2)
constexpr double kBlockX0 = 1.0, kBlockX1 = 1.2, kBlockY0 = 0.0, kBlockY1 = 0.2, kBlock = 0.1;
double Block(double x, double y) {
  return x >= kBlockX0 && x < kBlockX1 && y >= kBlockY0 && y < kBlockY1 ? kBlock : 0.0;
}
MapSnapshot BlockSnapshot() {
  SyntheticTerrain t;
  t.height = Block;
  MapSnapshot s;
  FillSnapshot(t, kMinX, kMinY, kSize, kSize, kRes, &s);
  return s;
}

TEST(MapTerrainQuery, SampleOnASlopeIsExactAndCarriesTheCellsLayers) {
  const MapSnapshot s = SlopeSnapshot();
  const MapTerrainQuery q(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.215, 2.185), uy(-0.985, 0.985);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    const foothold::TerrainSample t = q.Sample(p);
    ASSERT_TRUE(t.known) << p.transpose();
    EXPECT_TRUE(t.observed);
    EXPECT_NEAR(t.height_m, Slope(p.x(), p.y()), 2e-6) << p.transpose();  // bilinear: exact on a plane
    EXPECT_NEAR(t.variance_m2, 1e-4, 1e-9);
    EXPECT_LT((t.normal - kSlopeNormal).norm(), 1e-6);
    EXPECT_EQ(t.score, 1.0);
    EXPECT_TRUE(t.safe);
  }
  // the last half cell of the submap has no fourth neighbour: the cell's own height
  const foothold::TerrainSample edge = q.Sample({2.197, 0.0});
  ASSERT_TRUE(edge.known);
  EXPECT_NEAR(edge.height_m, Slope(2.19, 0.01), 2e-6);
  // outside the submap
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(2.2001, 0.0), Eigen::Vector2d(0.1999, 0.0),
                                   Eigen::Vector2d(1.0, 1.0001), Eigen::Vector2d(1.0, -1.0001)}) {
    const foothold::TerrainSample t = q.Sample(p);
    EXPECT_FALSE(t.known) << p.transpose();
    EXPECT_TRUE(std::isnan(t.height_m));
    EXPECT_EQ(t.normal, Eigen::Vector3d::UnitZ());
    EXPECT_FALSE(t.safe);
  }
}

TEST(MapTerrainQuery, SampleOnAStepIsExactHalfACellFromTheEdge) {
  const MapSnapshot s = StepSnapshot();
  const MapTerrainQuery q(s);
  for (double x = 0.3; x < 2.1; x += 0.0037) {
    const foothold::TerrainSample t = q.Sample({x, 0.123});
    ASSERT_TRUE(t.known);
    if (std::abs(x - kEdgeX) >= 0.5 * kRes) {
      EXPECT_NEAR(t.height_m, Step(x, 0.0), 1e-7) << x;
    } else {
      EXPECT_GE(t.height_m, 0.0);
      EXPECT_LE(t.height_m, kStep + 1e-7);
    }
    EXPECT_EQ(t.safe, std::abs(std::floor(x / kRes) * kRes + 0.5 * kRes - kEdgeX) > 0.03 + 1e-9) << x;
  }
}

TEST(MapTerrainQuery, HolesAreUnknownAndTheirNeighboursUseTheCellHeight) {
  auto hole = [](double x, double y) { return std::hypot(x - 1.0, y) <= 0.1; };
  const MapSnapshot s = SlopeSnapshot(hole);
  const MapTerrainQuery q(s);
  const foothold::TerrainSample in = q.Sample({1.0, 0.0});
  EXPECT_FALSE(in.known);
  EXPECT_FALSE(in.observed);
  EXPECT_TRUE(std::isnan(in.height_m));
  EXPECT_TRUE(std::isnan(in.variance_m2));
  // the cell centred at (1.11, 0.01) is known, its neighbour towards the hole is not:
  // the height is the cell's, not an interpolation with the hole
  const foothold::TerrainSample beside = q.Sample({1.101, 0.001});
  ASSERT_TRUE(beside.known);
  EXPECT_NEAR(beside.height_m, Slope(1.11, 0.01), 2e-6);
}

TEST(MapTerrainQuery, ClosestUnsafeFindsTheStepEdgeLikeTheProcessorsSearch) {
  const MapSnapshot s = StepSnapshot();
  const MapTerrainQuery q(s);
  for (double y : {-0.3, 0.0, 0.105, 0.41}) {
    const foothold::UnsafeCellQuery up = q.ClosestUnsafe({0.8, y}, {1.4, y});
    ASSERT_TRUE(up.found) << y;
    EXPECT_NEAR(up.p_world_edge.x(), kEdgeX, 1e-9);  // the boundary of the height jump
    EXPECT_NEAR(up.p_world_edge.y(), y, 1e-9);
    EXPECT_NEAR(up.distance_to_edge_m, kEdgeX - 0.8, 1e-9);
    EXPECT_NEAR(up.edge_height_change_m, kStep, 1e-6);
    const foothold::UnsafeCellQuery down = q.ClosestUnsafe({1.3, y}, {0.8, y});
    ASSERT_TRUE(down.found);
    EXPECT_NEAR(down.p_world_edge.x(), kEdgeX, 1e-9);
    EXPECT_NEAR(down.edge_height_change_m, -kStep, 1e-6);
  }
  // the same code as perception's search
  const Eigen::Vector2d a(0.85, -0.25), b(1.3, 0.2);
  const perception::UnsafeSearchResult r = perception::FindClosestUnsafe(s.layers, s.config, a, b);
  const foothold::UnsafeCellQuery diag = q.ClosestUnsafe(a, b);
  ASSERT_TRUE(r.found && diag.found);
  EXPECT_EQ(diag.p_world_edge, r.p_odom_edge);
  EXPECT_EQ(diag.distance_to_edge_m, r.distance_to_edge_m);
  EXPECT_EQ(diag.edge_height_change_m, r.edge_height_change_m);
  // nothing unsafe on the top, nor along the floor
  EXPECT_FALSE(q.ClosestUnsafe({1.1, 0.0}, {1.5, 0.2}).found);
  EXPECT_FALSE(q.ClosestUnsafe({0.3, -0.5}, {0.9, 0.5}).found);
}

TEST(MapTerrainQuery, MaxHeightAlongReachesTheStepExactlyAtTheCorridorRadius) {
  const MapSnapshot s = StepSnapshot();
  const MapTerrainQuery q(s);
  const Eigen::Vector2d a(0.5, 0.01), b(0.95, 0.01);  // ends 5 cm before the riser
  const foothold::TerrainProfile short_of = q.MaxHeightAlong(a, b, 0.05 - 1e-9);
  ASSERT_TRUE(short_of.known);
  EXPECT_EQ(short_of.max_height_m, 0.0);
  EXPECT_EQ(short_of.unknown_cells, 0);
  const foothold::TerrainProfile reaching = q.MaxHeightAlong(a, b, 0.05 + 1e-9);
  EXPECT_NEAR(reaching.max_height_m, kStep, 1e-7);
  EXPECT_NEAR(reaching.p_world_max.x(), kEdgeX + 0.5 * kRes, 1e-12);
  // the swing across the riser sees the top
  const foothold::TerrainProfile across = q.MaxHeightAlong({0.8, 0.0}, {1.3, 0.0}, 0.0);
  EXPECT_NEAR(across.max_height_m, kStep, 1e-7);
  EXPECT_GT(across.p_world_max.x(), kEdgeX);
}

TEST(MapTerrainQuery, MaxHeightAlongIsExactAtCornersOfTheTerrain) {
  const MapSnapshot s = BlockSnapshot();
  const MapTerrainQuery q(s);
  // endpoint against the block's corner (1.0, 0.0): distance 0.05 sqrt 2
  const double d_end = 0.05 * std::sqrt(2.0);
  const Eigen::Vector2d a(0.6, -0.4), b(0.95, -0.05);
  EXPECT_EQ(q.MaxHeightAlong(a, b, d_end - 1e-9).max_height_m, 0.0);
  EXPECT_NEAR(q.MaxHeightAlong(a, b, d_end + 1e-9).max_height_m, kBlock, 1e-7);
  // the block's corner against the segment's interior: the segment x + y = 0.9 passes
  // the corner (1.0, 0.0) at 0.1 / sqrt 2 (nearest at (0.95, -0.05)) and misses the
  // block (x + y >= 1 there)
  const double d_side = 0.1 / std::sqrt(2.0);
  const Eigen::Vector2d c(0.6, 0.3), e(1.1, -0.2);
  EXPECT_EQ(q.MaxHeightAlong(c, e, d_side - 1e-9).max_height_m, 0.0);
  const foothold::TerrainProfile hit = q.MaxHeightAlong(c, e, d_side + 1e-9);
  EXPECT_NEAR(hit.max_height_m, kBlock, 1e-7);
  EXPECT_NEAR(hit.p_world_max.x(), kBlockX0 + 0.5 * kRes, 1e-12);
  EXPECT_NEAR(hit.p_world_max.y(), kBlockY0 + 0.5 * kRes, 1e-12);
}

TEST(MapTerrainQuery, MaxHeightAlongCountsTheHolesInTheCorridor) {
  auto hole = [](double x, double y) { return std::hypot(x - 1.0, y) <= 0.1; };
  const MapSnapshot s = SlopeSnapshot(hole);
  const MapTerrainQuery q(s);
  // the row of cells y in [0, 0.02), centres 0.71 ... 1.29: 30 cells, of which the
  // centres 0.91 ... 1.09 (|x - 1| <= 0.0995) are holes
  const foothold::TerrainProfile p = q.MaxHeightAlong({0.71, 0.01}, {1.29, 0.01}, 0.0);
  ASSERT_TRUE(p.known);
  EXPECT_EQ(p.unknown_cells, 10);
  EXPECT_NEAR(p.max_height_m, Slope(1.29, 0.01), 2e-6);
  EXPECT_NEAR(p.p_world_max.x(), 1.29, 1e-12);
  EXPECT_NEAR(p.p_world_max.y(), 0.01, 1e-12);
  // entirely inside the hole
  const foothold::TerrainProfile none = q.MaxHeightAlong({0.98, 0.0}, {1.02, 0.0}, 0.01);
  EXPECT_FALSE(none.known);
  EXPECT_TRUE(std::isnan(none.max_height_m));
  EXPECT_GT(none.unknown_cells, 0);
}

// independent oracle: the corridor by sampling each cell's square (spacing 1 mm), so a
// cell is certainly in (sampled distance <= r), certainly out (> r + 1 mm) or undecided
TEST(MapTerrainQuery, MaxHeightAlongMatchesABruteForceCorridor) {
  MapSnapshot s = SlopeSnapshot();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uh(-0.2f, 0.3f);
  for (int i = 0; i < kSize; ++i)
    for (int j = 0; j < kSize; ++j) s.layers.elevation.at<float>(i, j) = uh(rng);
  const MapTerrainQuery q(s);
  std::uniform_real_distribution<double> ux(0.1, 2.3), uy(-1.1, 1.1), ur(0.0, 0.08), ud(-0.3, 0.3);
  auto distance = [](const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
  };
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector2d a(ux(rng), uy(rng));
    const Eigen::Vector2d b = a + Eigen::Vector2d(ud(rng), ud(rng));
    const double r = ur(rng);
    float in_max = -1e9f, maybe_max = -1e9f;
    // every cell that can be within r + 1 mm (the bounding box and one cell more)
    const Eigen::Vector2d lo = a.cwiseMin(b).array() - r - kRes, hi = a.cwiseMax(b).array() + r + kRes;
    const int i0 = std::max(0, static_cast<int>(std::floor(lo.x() / kRes)) - kMinX);
    const int i1 = std::min(kSize - 1, static_cast<int>(std::floor(hi.x() / kRes)) - kMinX);
    const int j0 = std::max(0, static_cast<int>(std::floor(lo.y() / kRes)) - kMinY);
    const int j1 = std::min(kSize - 1, static_cast<int>(std::floor(hi.y() / kRes)) - kMinY);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double x0 = (kMinX + i) * kRes, y0 = (kMinY + j) * kRes;
        double best = 1e9;
        for (int u = 0; u <= 20; ++u)
          for (int v = 0; v <= 20; ++v) {
            best = std::min(best, distance({x0 + u * 0.001, y0 + v * 0.001}, a, b));
          }
        const float h = s.layers.elevation.at<float>(i, j);
        if (best <= r) in_max = std::max(in_max, h);
        if (best <= r + 0.001) maybe_max = std::max(maybe_max, h);
      }
    const foothold::TerrainProfile p = q.MaxHeightAlong(a, b, r);
    if (maybe_max < -1e8f) {
      EXPECT_FALSE(p.known) << k;
      continue;
    }
    if (in_max > -1e8f) {
      ASSERT_TRUE(p.known) << k;
    }
    if (!p.known) continue;  // only undecided cells: either answer is right
    EXPECT_GE(p.max_height_m, in_max) << k;
    EXPECT_LE(p.max_height_m, maybe_max) << k;
    // the reported cell holds that height and lies within the corridor's reach
    EXPECT_LE(distance(p.p_world_max, a, b), r + std::sqrt(0.5) * kRes + 1e-9) << k;
  }
}

TEST(MapTerrainQuery, BadInputAnswersUnknown) {
  const MapSnapshot s = StepSnapshot();
  const MapTerrainQuery q(s);
  EXPECT_FALSE(q.Sample({kNaN, 0.0}).known);
  EXPECT_FALSE(q.Sample({1e300, 0.0}).known);
  EXPECT_FALSE(q.ClosestUnsafe({kNaN, 0.0}, {1.4, 0.0}).found);
  EXPECT_FALSE(q.ClosestUnsafe({0.8, 0.0}, {1e300, 0.0}).found);
  EXPECT_FALSE(q.MaxHeightAlong({kNaN, 0.0}, {1.4, 0.0}, 0.05).known);
  EXPECT_FALSE(q.MaxHeightAlong({0.8, 0.0}, {1.4, 0.0}, std::numeric_limits<double>::infinity()).known);
  // a negative or NaN radius is the segment itself
  EXPECT_NEAR(q.MaxHeightAlong({0.8, 0.0}, {1.4, 0.0}, -1.0).max_height_m, kStep, 1e-7);
  EXPECT_NEAR(q.MaxHeightAlong({0.8, 0.0}, {1.4, 0.0}, kNaN).max_height_m, kStep, 1e-7);
  // far away: nothing of the submap
  const foothold::TerrainProfile far = q.MaxHeightAlong({50.0, 50.0}, {51.0, 50.0}, 0.1);
  EXPECT_FALSE(far.known);
  EXPECT_EQ(far.unknown_cells, 0);
  // an empty snapshot
  const MapSnapshot empty;
  const MapTerrainQuery none(empty);
  EXPECT_FALSE(none.Sample({1.0, 0.0}).known);
  EXPECT_FALSE(none.ClosestUnsafe({0.8, 0.0}, {1.4, 0.0}).found);
  EXPECT_FALSE(none.MaxHeightAlong({0.8, 0.0}, {1.4, 0.0}, 0.1).known);
}

TEST(MapTerrainQuery, QueriesDoNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  {
    // the guard is live: it sees an allocation
    stride::testing::MallocCounter counter;
    auto* v = new std::vector<int>(10);
    asm volatile("" : : "r"(v), "r"(v->data()) : "memory");
    delete v;
    EXPECT_GE(counter.count(), 2u);
  }
  const MapSnapshot s = StepSnapshot();
  const MapTerrainQuery q(s);
  const foothold::TerrainQuery& terrain = q;  // through the interface, as the planner asks
  double sink = 0.0;
  std::size_t allocations = 0;
  {
    stride::testing::MallocCounter counter;
    for (int k = 0; k < 200; ++k) {
      const double y = -0.5 + 0.005 * k;
      sink += terrain.Sample({0.5 + 0.007 * k, y}).height_m;
      sink += terrain.ClosestUnsafe({0.8, y}, {1.4, y + 0.1}).distance_to_edge_m;
      sink += terrain.MaxHeightAlong({0.8, y}, {1.3, y - 0.1}, 0.04).max_height_m;
      sink += terrain.Sample({kNaN, y}).known;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace stride::app
