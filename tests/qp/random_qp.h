// Seeded random QP families for tests and benchmarks of the dense QP solver.
#pragma once

#include <random>

#include "ipopt_qp.h"

namespace stride::qp::testing {

struct RandomQpOptions {
  bool bounds = false;          // add finite lb / ub around the feasible point
  double tight_fraction = 0.3;  // share of inequality rows tight at the feasible point
  double gradient_scale = 3.0;  // larger -> more constraints active at the optimum
};

// Feasible by construction: rows are built around a random point x_f (equalities hold
// there, inequalities hold with slack >= 0). H = M M'/n + alpha I, alpha in [0.01, 1].
QpData RandomFeasibleQp(std::mt19937& rng, int n, int n_eq, int n_in, const RandomQpOptions& options = {});

}  // namespace stride::qp::testing
