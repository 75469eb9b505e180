// Every gait x Table 6.2 column: SQP equals Ipopt and the plan is physically valid.
#include <gtest/gtest.h>

#include "motion_solver_checks.h"

namespace stride::motion {
namespace {

using namespace testing;  // NOLINT

class AllGaits : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(AllGaits, SqpEqualsIpoptAndPlanIsValid) {
  const auto [gait_name, column] = GetParam();
  const TableColumn col = TableColumns()[column];
  if (IsFlying(gait_name) && col.dofs == DofSet::kXy) GTEST_SKIP() << "flight needs z";
  const MotionConfig cfg = ColumnConfig(col);
  for (const uint32_t seed : {1u, 2u}) {
    SyntheticOptions o;
    o.seed = seed;
    o.foothold_height_noise = seed == 1 ? 0.0 : 0.04;
    o.velocity = seed == 1 ? Eigen::Vector2d(0.3, 0.0) : Eigen::Vector2d(0.2, 0.1);
    o.yaw_rate = seed == 1 ? 0.0 : 0.3;
    const gait::ContactSchedule s = gait::BuildContactSchedule(Gait(gait_name));
    MotionProblem p;
    p.Setup(cfg, MakeSyntheticInputs(s, o));
    const Compared c = SolveBoth(p, cfg);
    const std::string what = gait_name + " / " + col.name + " seed " + std::to_string(seed);
    ExpectSqpMatchesIpopt(c, what);
    ExpectPhysicallyValid(p, c.sqp.x, what);
  }
}

INSTANTIATE_TEST_SUITE_P(Table62, AllGaits,
                         ::testing::Combine(::testing::ValuesIn(GaitNames()), ::testing::Range(0, 6)));

}  // namespace
}  // namespace stride::motion
