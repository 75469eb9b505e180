// MapService: snapshots are deep copies of the processed layers, each reader keeps its
// snapshot until its own next Acquire, nothing allocates after Configure, and a reader
// in another thread never sees a torn snapshot.
#include "app/map_service.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "app/synthetic_map.h"
#include "perception/elevation_map.h"
#include "test_support/malloc_counter.h"

namespace stride::app {
namespace {

// a configured processor (its layer geometry sizes the service) and a synthetic layer
// set of that geometry to publish
class MapServiceTest : public ::testing::Test {
 protected:
  MapServiceTest() {
    perception::ElevationMapConfig map;
    map.length_x_m = map.length_y_m = 1.0;  // 50 x 50 cells
    processor_.Configure(perception::MapProcessingConfig{}, map);
    service_.Configure(processor_);
    testing::SyntheticTerrain t;
    t.height = [](double x, double y) { return 0.1 * x + 0.2 * y; };
    const auto& L = processor_.layers();
    testing::FillSnapshot(t, -25, -20, L.size_x, L.size_y, L.resolution, &source_);
  }
  // every cell's elevation = value
  void SetElevation(float value) { source_.layers.elevation.setTo(value); }

  perception::MapProcessor processor_;
  MapService service_;
  MapSnapshot source_;
};

TEST_F(MapServiceTest, NothingBeforeTheFirstPublication) {
  EXPECT_EQ(service_.planner().Acquire(), nullptr);
  EXPECT_EQ(service_.control().Acquire(), nullptr);
  EXPECT_EQ(service_.control().current(), nullptr);
  EXPECT_EQ(service_.published(), 0u);
}

TEST_F(MapServiceTest, ASnapshotIsADeepCopyWithGeometryStampAndSequence) {
  perception::ProcessStatus status;
  status.observed = 7;
  EXPECT_EQ(service_.Publish(source_.layers, status, 12.5), 1u);
  const MapSnapshot* s = service_.planner().Acquire();
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->sequence, 1u);
  EXPECT_EQ(s->map_stamp_s, 12.5);
  EXPECT_EQ(s->status.observed, 7);
  EXPECT_EQ(s->config, processor_.config());
  const auto& from = source_.layers;
  const auto& to = s->layers;
  EXPECT_EQ(to.min_index_x, -25);
  EXPECT_EQ(to.min_index_y, -20);
  EXPECT_EQ(to.size_x, from.size_x);
  EXPECT_EQ(to.size_y, from.size_y);
  EXPECT_EQ(to.resolution, from.resolution);
  for (const auto& [a, b] : {std::pair{&from.elevation, &to.elevation},
                             {&from.variance, &to.variance},
                             {&from.normal_x, &to.normal_x},
                             {&from.normal_y, &to.normal_y},
                             {&from.normal_z, &to.normal_z},
                             {&from.score, &to.score},
                             {&from.observed, &to.observed},
                             {&from.known, &to.known},
                             {&from.binary, &to.binary}}) {
    ASSERT_EQ(a->size(), b->size());
    EXPECT_NE(a->data, b->data);  // own memory
    EXPECT_EQ(cv::norm(*a, *b, cv::NORM_INF), 0.0);
  }
  // the features the snapshot does not carry stay empty
  EXPECT_TRUE(to.slope.empty() && to.curvature.empty() && to.roughness.empty() && to.step.empty() &&
              to.uncertainty.empty());
  // changing the source later does not change the snapshot
  SetElevation(3.0f);
  EXPECT_NEAR(s->layers.elevation.at<float>(0, 0), 0.1 * (-24.5 * 0.02) + 0.2 * (-19.5 * 0.02), 1e-7);
}

TEST_F(MapServiceTest, EachReaderKeepsItsSnapshotUntilItsNextAcquire) {
  SetElevation(1.0f);
  service_.Publish(source_.layers, {}, 1.0);
  const MapSnapshot* planner_first = service_.planner().Acquire();
  ASSERT_NE(planner_first, nullptr);
  for (int k = 2; k <= 6; ++k) {
    SetElevation(static_cast<float>(k));
    service_.Publish(source_.layers, {}, k);
  }
  // the planner did not acquire again: its snapshot is untouched by five publications
  EXPECT_EQ(planner_first->sequence, 1u);
  EXPECT_EQ(planner_first->layers.elevation.at<float>(3, 4), 1.0f);
  EXPECT_EQ(service_.planner().current(), planner_first);
  // the control reader never acquired: it gets the newest one; so does the planner now
  const MapSnapshot* control = service_.control().Acquire();
  ASSERT_NE(control, nullptr);
  EXPECT_EQ(control->sequence, 6u);
  const MapSnapshot* planner_newest = service_.planner().Acquire();
  EXPECT_EQ(planner_newest->sequence, 6u);
  EXPECT_EQ(planner_newest->layers.elevation.at<float>(3, 4), 6.0f);
  // nothing new: the same snapshot again
  EXPECT_EQ(service_.planner().Acquire(), planner_newest);
}

TEST_F(MapServiceTest, AMismatchedLayerSetIsNotPublished) {
  MapSnapshot other;
  testing::SyntheticTerrain t;
  t.height = [](double, double) { return 0.0; };
  testing::FillSnapshot(t, 0, 0, 10, 10, 0.02, &other);
  EXPECT_EQ(service_.Publish(other.layers, {}, 1.0), 0u);
  EXPECT_EQ(service_.planner().Acquire(), nullptr);
  perception::MapProcessor unconfigured;
  MapService service;
  EXPECT_THROW(service.Configure(unconfigured), std::invalid_argument);
}

TEST_F(MapServiceTest, PublishAndAcquireDoNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  std::size_t allocations = 0;
  std::uint64_t last = 0;
  {
    stride::testing::MallocCounter counter;
    for (int k = 0; k < 20; ++k) {
      service_.Publish(source_.layers, {}, k);
      if (k % 3 == 0) last = service_.planner().Acquire()->sequence;
      if (k % 5 == 0) service_.control().Acquire();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(last, 19u);
}

// a writer thread publishes snapshots whose every elevation cell is the sequence
// number; two reader threads check that each snapshot they get is whole and that the
// sequence never goes back
TEST_F(MapServiceTest, ReadersInOtherThreadsNeverSeeATornSnapshot) {
  constexpr int kPublications = 400;
  std::atomic<bool> done{false};
  std::atomic<int> torn{0}, backwards{0}, seen{0};
  auto read = [&](MapReader& reader) {
    std::uint64_t previous = 0;
    while (!done.load()) {
      const MapSnapshot* s = reader.Acquire();
      if (!s) continue;
      if (s->sequence < previous) ++backwards;
      if (s->sequence != previous) ++seen;
      previous = s->sequence;
      const auto expected = static_cast<float>(s->sequence);
      const cv::Mat& e = s->layers.elevation;
      for (int i = 0; i < e.rows; i += 7)
        for (int j = 0; j < e.cols; j += 3)
          if (e.at<float>(i, j) != expected) ++torn;
      if (e.at<float>(e.rows - 1, e.cols - 1) != expected) ++torn;
    }
  };
  std::thread planner(read, std::ref(service_.planner()));
  std::thread control(read, std::ref(service_.control()));
  for (int k = 1; k <= kPublications; ++k) {
    SetElevation(static_cast<float>(k));
    ASSERT_EQ(service_.Publish(source_.layers, {}, k), static_cast<std::uint64_t>(k));
    if (k % 50 == 0) std::this_thread::yield();
  }
  done = true;
  planner.join();
  control.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(backwards.load(), 0);
  EXPECT_GT(seen.load(), 0);
  EXPECT_EQ(service_.planner().Acquire()->sequence, static_cast<std::uint64_t>(kPublications));
}

}  // namespace
}  // namespace stride::app
