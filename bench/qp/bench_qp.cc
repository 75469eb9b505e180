// DenseQpSolver vs Ipopt on a whole-body-control-sized QP (30 variables, 18
// equalities, 40 inequalities) and on a motion-plan-sized QP (360 variables, 190
// equalities, 300 inequalities), both seeded random problems with many active rows.
//   cold: FactorizeHessian + Solve from an empty active set, every iteration.
//   cold_ineq: Hessian and equality factorisations reused (same H, same A_eq), but no
//         warm start: every active inequality is found by dual iterations.
//   warm: Hessian factorised once; each iteration solves a QP whose gradient is
//         perturbed (a new control tick), warm-started from the previous active set;
//         the constraint matrices are unchanged, so the previous factorisation of the
//         active rows is reused (the SQP / receding-horizon case with linear rows).
//   warm_new_rows: as warm, but every inequality row is perturbed each tick (the WBC
//         case: Jacobians change), so every active row is re-added; only the
//         Hessian and equality factorisations are reused.
// Ipopt gets the exact Hessian, tol 1e-8 (its default) for a fair speed comparison.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "ipopt_qp.h"
#include "qp/dense_qp.h"
#include "random_qp.h"

namespace stride::qp {
namespace {

using testing::QpData;

struct Family {
  int n, n_eq, n_in;
};
constexpr Family kWbc{30, 18, 40};
constexpr Family kMotion{360, 190, 300};

// One base problem plus a ring of perturbed gradients (consecutive ticks).
struct Workload {
  QpData qp;
  std::vector<Eigen::VectorXd> gradients;
  std::vector<Eigen::MatrixXd> inequality_rows;
};

Workload MakeWorkload(const Family& f) {
  std::mt19937 rng(2024);
  Workload w;
  w.qp = testing::RandomFeasibleQp(rng, f.n, f.n_eq, f.n_in, {.gradient_scale = 10.0});
  std::normal_distribution<double> normal(0.0, 0.05);
  for (int k = 0; k < 16; ++k) {
    Eigen::VectorXd g = w.qp.g;
    for (int i = 0; i < f.n; ++i) g(i) += normal(rng);
    w.gradients.push_back(g);
    Eigen::MatrixXd A = w.qp.A_in;
    for (int c = 0; c < A.cols(); ++c) {
      for (int r = 0; r < A.rows(); ++r) A(r, c) += 1e-3 * normal(rng);
    }
    w.inequality_rows.push_back(A);
  }
  return w;
}

// The four timed modes of our solver (see the top of the file).
enum class Mode { kCold, kColdIneq, kWarm, kWarmNewRows };

void RunOurs(benchmark::State& state, const Family& f, Mode mode) {
  const Workload w = MakeWorkload(f);
  const bool warm = mode == Mode::kWarm || mode == Mode::kWarmNewRows;
  QpSettings settings;
  settings.warm_start_from_previous = warm;
  DenseQpSolver solver;
  solver.Configure(f.n, f.n_eq, f.n_in, settings);
  Eigen::VectorXd x(f.n);
  if (mode != Mode::kCold) solver.FactorizeHessian(w.qp.H);
  // the warm modes start from the base problem's active set
  if (warm) solver.Solve(w.qp.g, w.qp.A_eq, w.qp.b_eq, w.qp.A_in, w.qp.b_in, x);
  size_t k = 0;
  int iterations = 0;
  for (auto _ : state) {
    const size_t i = k++ % w.gradients.size();
    if (mode == Mode::kCold) solver.FactorizeHessian(w.qp.H);
    const Eigen::MatrixXd& A_in = mode == Mode::kWarmNewRows ? w.inequality_rows[i] : w.qp.A_in;
    const QpStatus status = solver.Solve(w.gradients[i], w.qp.A_eq, w.qp.b_eq, A_in, w.qp.b_in, x);
    if (status != QpStatus::kOptimal) state.SkipWithError(ToString(status));
    iterations += solver.iterations();
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["active"] = static_cast<double>(solver.active_set().size());
  state.counters["qp_iter"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

void BM_OursCold(benchmark::State& state, Family f) { RunOurs(state, f, Mode::kCold); }
// Hessian and equality factorisations reused, inequalities from an empty active set.
void BM_OursColdIneq(benchmark::State& state, Family f) { RunOurs(state, f, Mode::kColdIneq); }
void BM_OursWarm(benchmark::State& state, Family f) { RunOurs(state, f, Mode::kWarm); }
void BM_OursWarmNewRows(benchmark::State& state, Family f) { RunOurs(state, f, Mode::kWarmNewRows); }

void BM_Ipopt(benchmark::State& state, Family f) {
  Workload w = MakeWorkload(f);
  size_t k = 0;
  int iterations = 0;
  for (auto _ : state) {
    w.qp.g = w.gradients[k++ % w.gradients.size()];
    const testing::IpoptResult r = testing::SolveWithIpopt(w.qp, 1e-8);
    if (!r.success) state.SkipWithError("ipopt failed");
    iterations += r.iterations;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipopt_iter"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_OursCold, wbc_30x18x40, kWbc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursColdIneq, wbc_30x18x40, kWbc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursWarm, wbc_30x18x40, kWbc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursWarmNewRows, wbc_30x18x40, kWbc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Ipopt, wbc_30x18x40, kWbc)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursCold, motion_360x190x300, kMotion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursColdIneq, motion_360x190x300, kMotion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursWarm, motion_360x190x300, kMotion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OursWarmNewRows, motion_360x190x300, kMotion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Ipopt, motion_360x190x300, kMotion)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stride::qp

BENCHMARK_MAIN();
