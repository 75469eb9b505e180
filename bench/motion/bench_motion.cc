// bench_motion: thesis Table 6.2 layout (CoM motion plan time per gait and DoF /
// kinematic-constraint configuration, horizons of Table 6.3) with our SQP, Ipopt on the
// identical problems, the thesis values, and our constraint counts next to Table 6.3.
// A plan time covers problem setup (objective and constraint assembly), the Hessian
// factorisation and the solve (synthetic footholds, 0.3 m/s forward), in two modes:
// cold (regularizer as initial guess, empty QP active set, `samples` start phases spread
// over the stride) and replan (receding horizon shifted by --replan-dt per plan, warm
// from the previous plan). Ipopt solves the first problems of each mode from the same
// initial guesses.
// Usage: bench_motion [--samples N] [--ipopt-samples M] [--write path.md]
//   [--gait file] [--config column 0-5] [--constraint-hessian] [--replan-dt s]
//   [--motion-config yaml] [--diag] [--no-mallopt]
#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "motion/ipopt_backend.h"
#include "motion/sqp_solver.h"
#include "test_support/synthetic_motion_inputs.h"

namespace stride::motion {
namespace {

struct Column {
  const char* name;
  DofSet dofs;
  bool kin;
  Vector6d w;
};

struct GaitRow {
  const char* file;
  const char* label;
  double thesis[6];  // Table 6.2 [ms], < 0: not reported
  int t63[4];        // Table 6.3: QP ineq, SQP ineq, kinematic, total
};

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int Run(int argc, char** argv) {
  int samples = 15, ipopt_samples = 3;
  std::string write, only_gait, config_file;
  int only_config = -1;
  bool diag = false, use_mallopt = true, constraint_hessian = false;
  double replan_dt = 0.05;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--gait") && i + 1 < argc) only_gait = argv[++i];
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) only_config = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--diag")) diag = true;
    if (!std::strcmp(argv[i], "--no-mallopt")) use_mallopt = false;
    if (!std::strcmp(argv[i], "--constraint-hessian")) constraint_hessian = true;
    if (!std::strcmp(argv[i], "--replan-dt") && i + 1 < argc) replan_dt = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--motion-config") && i + 1 < argc) config_file = argv[++i];
    if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) samples = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--ipopt-samples") && i + 1 < argc) ipopt_samples = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--write") && i + 1 < argc) write = argv[++i];
  }
  if (use_mallopt) {
    // as a real-time process would: freed workspaces stay in the heap (no mmap / trim),
    // so a replan that needs a workspace of a size seen before gets it without page faults
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
  }
  const std::string src = STRIDE_SOURCE_DIR;
  if (config_file.empty()) config_file = src + "/config/motion/motion_optimizer.yaml";
  const MotionConfig base = LoadMotionConfig(config_file);
  Vector6d z, zpr, all;
  z << 0, 0, 1, 0, 0, 0;
  zpr << 0, 0, 1, 0, 1, 1;
  all.setOnes();
  const Column cols[6] = {{"xy", DofSet::kXy, false, all},
                          {"xyz", DofSet::kXyz, false, all},
                          {"all 6", DofSet::kAll, false, all},
                          {"6+kin z", DofSet::kAll, true, z},
                          {"6+kin z,pitch,roll", DofSet::kAll, true, zpr},
                          {"6+kin all", DofSet::kAll, true, all}};
  const GaitRow gaits[] = {
      {"static_walk", "static walk", {1.895, 17.757, 89.397, 131.533, 135.070, 139.36}, {135, 136, 328, 464}},
      {"static_walk_no_stance",
       "static walk, no stance",
       {0.730, 4.709, 20.663, 37.764, 40.852, 41.826},
       {123, 111, 296, 407}},
      {"trot", "trot", {0.8255, 5.014, 18.183, 31.069, 44.065, 48.276}, {111, 132, 264, 396}},
      {"flying_trot", "flying trot", {-1, 3.892, 6.949, 30.462, 19.944, 21.082}, {105, 124, 248, 372}},
      {"pace", "pace", {1.090, 10.504, 22.990, 84.950, 81.295, 123.724}, {324, 416, 832, 1248}},
      {"flying_pace", "flying pace", {-1, 8.097, 36.697, 58.232, 46.133, 68.440}, {324, 416, 832, 1248}},
      {"dynamic_lateral_walk", "dynamic lateral walk", {-1, -1, -1, -1, -1, -1}, {-1, -1, -1, -1}},
  };
  std::ostringstream md, counts;
  md << "# bench_motion: CoM motion plan time (thesis Table 6.2 layout)\n\n"
     << "Per cell, " << samples << " plans: **cold** = initial guess from the path regularizer, "
     << "empty QP active set, start phases spread over the stride; **replan** = a receding-"
     << "horizon sequence (horizon shifted by " << replan_dt << " s per plan, state taken from "
     << "the previous plan, previous solution as initial guess and eq 4.10 term, QP active set "
     << "of the previous plan of the same problem shape). Plan time = problem setup + Hessian "
     << "factorisation + SQP solve (wall clock, median / max [ms]; cpu = thread CPU time "
     << "median). Ipopt solves " << ipopt_samples << " of the same problems per mode from the "
     << "same initial guess (median [ms]); x Ipopt compares medians of the same mode. "
     << "obj rel diff: worst SQP/Ipopt objective difference. it: max SQP iterations.\n\n";
  md << "| gait | config | cold med | cold max | cold it | replan med | replan max | replan cpu | "
        "replan it | Ipopt cold | Ipopt replan | thesis | x thesis cold | x thesis replan | "
        "x Ipopt cold | x Ipopt replan | obj rel diff | status |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  counts << "\n## Constraint counts, 6 DoF + kinematic (ours vs thesis Table 6.3)\n\n"
         << "Ours: linear inequalities (ZMP + path-deviation rows + finite bounds) / "
            "inequality rows without kinematic / kinematic rows / all inequality rows "
            "(+ equalities, variables).\n\n"
         << "| gait | tau [s] | splines | vars | eq | ZMP | path | bounds | kin | total ineq | "
            "thesis QP/SQP/kin/total |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  using Clock = std::chrono::steady_clock;
  auto ms_since = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  bool all_ok = true;
  for (const GaitRow& g : gaits) {
    if (!only_gait.empty() && only_gait != g.file) continue;
    const gait::GaitPattern pattern = gait::LoadGaitPattern(src + "/config/gaits/" + g.file + ".yaml");
    for (int c = 0; c < 6; ++c) {
      if (only_config >= 0 && only_config != c) continue;
      const Column& col = cols[c];
      const bool flying = std::string(g.file).rfind("flying", 0) == 0;
      if (flying && col.dofs == DofSet::kXy) {
        md << "| " << g.label << " | " << col.name
           << " | - | - | - | - | - | - | - | - | - | - | - | - | - | - | - | n/a (flight needs z) |\n";
        continue;
      }
      MotionConfig cfg = base;
      cfg.dofs = col.dofs;
      cfg.kinematic_constraints = col.kin;
      cfg.kinematic_weights = col.w;
      cfg.sqp.constraint_hessian = constraint_hessian;
      // [mode]: 0 cold, 1 replan
      std::vector<double> t_sqp[2], c_sqp[2], t_ipopt[2];
      int max_it[2] = {0, 0};
      double worst_rel = 0.0;
      bool ok = true;
      std::string why;
      SqpSolver sqp;  // one solver and one problem per cell, as MotionOptimizer keeps them
      MotionProblem p;
      for (int mode = 0; mode < 2; ++mode) {
        MotionPlan previous;
        for (int s = 0; s < samples; ++s) {
          const bool replan = mode == 1;
          const double phase = replan ? s * replan_dt / pattern.stride_duration : static_cast<double>(s) / samples;
          const gait::ContactSchedule sched = gait::BuildContactSchedule(pattern, phase, pattern.horizon);
          MotionInputs in = MakeSyntheticInputs(sched, SyntheticOptions{});
          if (replan && s > 0) ShiftForReplan(previous, replan_dt, &in);
          const MotionPlan* warm = replan && s > 0 ? &previous : nullptr;
          const auto t0 = Clock::now();
          const double c0 = ThreadCpuMs();
          p.Setup(cfg, in);  // reuses the previous plan's storage where the sizes allow
          Eigen::VectorXd x0;
          p.InitialGuess(warm, replan_dt, &x0);
          const double t_setup = ms_since(t0);
          sqp.Configure(p, cfg.sqp);
          if (!replan || s == 0) sqp.ClearWarmStartActiveSet();
          const double t_configure = ms_since(t0) - t_setup;
          SolveResult r;
          sqp.Solve(p, x0, &r);
          t_sqp[mode].push_back(ms_since(t0));
          c_sqp[mode].push_back(ThreadCpuMs() - c0);
          max_it[mode] = std::max(max_it[mode], r.iterations);
          if (diag) {
            int by_type[5] = {0, 0, 0, 0, 0}, nb = 0;
            for (const int id : sqp.qp().active_set()) {
              if (id < p.num_inequalities()) {
                ++by_type[static_cast<int>(p.row_type(id))];
              } else {
                ++nb;
              }
            }
            std::printf(
                "  %s phase %.2f: %.3f ms (cpu %.3f; setup %.3f configure %.3f), it %d, qp it %d, "
                "n %d m %d, active path %d zmp %d kin %d bounds %d\n",
                replan ? "replan" : "cold", phase, t_sqp[mode].back(), c_sqp[mode].back(), t_setup, t_configure,
                r.iterations, r.qp_iterations, p.num_variables(), p.num_inequalities(), by_type[0] + by_type[1],
                by_type[2], by_type[3] + by_type[4], nb);
          }
          if (!(r.status == SolveStatus::kConverged && r.max_violation <= 1e-6)) {
            ok = false;
            why = std::string("sqp ") + ToString(r.status);
          }
          if (s < ipopt_samples || (replan && s >= samples - ipopt_samples)) {
            if (static_cast<int>(t_ipopt[mode].size()) < ipopt_samples) {
              const auto t1 = Clock::now();
              MotionProblem q;
              q.Setup(cfg, in);
              Eigen::VectorXd y0;
              q.InitialGuess(warm, replan_dt, &y0);
              SolveResult ri;
              SolveWithIpopt(q, y0, cfg.ipopt, &ri);
              t_ipopt[mode].push_back(ms_since(t1));
              if (ri.status != SolveStatus::kConverged) {
                ok = false;
                why = "ipopt failed";
              }
              worst_rel =
                  std::max(worst_rel, std::abs(r.objective - ri.objective) / std::max(1e-12, std::abs(ri.objective)));
            }
          }
          if (s == 0 && c == 5 && mode == 0) {
            const ProblemCounts& k = p.counts();
            counts << "| " << g.label << " | " << pattern.horizon << " | " << k.splines << " | " << k.variables << " | "
                   << k.equalities << " | " << k.zmp_rows << " | " << k.path_rows << " | " << k.bounds << " | "
                   << k.kinematic_rows << " | " << k.inequalities() << " | ";
            if (g.t63[0] >= 0) {
              counts << g.t63[0] << "/" << g.t63[1] << "/" << g.t63[2] << "/" << g.t63[3];
            } else {
              counts << "-";
            }
            counts << " |\n";
          }
          p.ExtractPlan(r.x, &previous);
        }
      }
      if (worst_rel >= 1e-3) {
        ok = false;
        why = "objective differs";
      }
      all_ok &= ok;
      double med[2], mx[2], imed[2];
      for (int mode = 0; mode < 2; ++mode) {
        med[mode] = Median(t_sqp[mode]);
        mx[mode] = *std::max_element(t_sqp[mode].begin(), t_sqp[mode].end());
        imed[mode] = Median(t_ipopt[mode]);
      }
      const double th = g.thesis[c];
      char thesis[32] = "-", xth0[32] = "-", xth1[32] = "-";
      if (th > 0) {
        std::snprintf(thesis, sizeof thesis, "%.3f", th);
        std::snprintf(xth0, sizeof xth0, "%.1fx", th / med[0]);
        std::snprintf(xth1, sizeof xth1, "%.1fx", th / med[1]);
      }
      char line[768];
      std::snprintf(line, sizeof line,
                    "| %s | %s | %.3f | %.3f | %d | %.3f | %.3f | %.3f | %d | %.2f | %.2f | %s | %s | "
                    "%s | %.0fx | %.0fx | %.1e | %s |\n",
                    g.label, col.name, med[0], mx[0], max_it[0], med[1], mx[1], Median(c_sqp[1]), max_it[1], imed[0],
                    imed[1], thesis, xth0, xth1, imed[0] / med[0], imed[1] / med[1], worst_rel,
                    ok ? "ok" : ("FAIL: " + why).c_str());
      md << line;
      std::fputs(line, stdout);
      std::fflush(stdout);
    }
  }
  const std::string text = md.str() + counts.str();
  std::printf("%s", counts.str().c_str());
  if (!write.empty()) std::ofstream(write) << text;
  return all_ok ? 0 : 1;
}

}  // namespace
}  // namespace stride::motion

int main(int argc, char** argv) { return stride::motion::Run(argc, argv); }
