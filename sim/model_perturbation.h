// Applies a scenario's model perturbations (scenarios/parser/perturbation_options.h) to
// stride-sim's MuJoCo model after the scene is loaded: base mass scale and centre-of-mass
// offset, a payload, friction scale, leg-joint damping and dry friction. (The drive
// strength and the command latency act in the drive path: sim_world.h.)
//
//   base mass scale s:  m_base <- s m_base, I_base <- s I_base (uniform density)
//   CoM offset d:       c_base <- c_base + d (base frame; inertia about the CoM kept)
//   payload (m_p, p):   one rigid body of base and point mass: m = m_base + m_p,
//                       c = (m_base c_base + m_p p) / m, inertia about c by the parallel
//                       axis theorem, re-diagonalised (body_inertia, body_iquat)
//   friction scale k:   the sliding coefficient of every geom times k (terrain and robot)
//   joint damping / frictionloss: dof_damping / dof_frictionloss of the 12 leg joints
// in this order; then the derived constants (subtree masses, mj_setConst) are recomputed.
// Not real-time code: called once, before the run.
#pragma once

#include <mujoco/mujoco.h>

#include "scenarios/parser/perturbation_options.h"

namespace stride::sim {

// `base_body`: the robot's base; `leg_dofs`: the dof addresses of the 12 leg joints.
// Throws std::invalid_argument when `model` has no such body.
void ApplyModelPerturbations(const scenario::PerturbationOptions& options, int base_body, const int* leg_dofs,
                             mjModel* model);

}  // namespace stride::sim
