#include "sim/model_perturbation.h"

#include <stdexcept>

#include "hal/robot_types.h"

namespace stride::sim {
namespace {

// the base's inertia about its CoM in base axes, 3x3 row-major, from diag + quat
void InertiaInBodyAxes(const mjModel* m, int body, mjtNum out[9]) {
  mjtNum rot[9], scaled[9];
  mju_quat2Mat(rot, m->body_iquat + 4 * body);
  // rot diag(I) rot^T
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) scaled[3 * r + c] = rot[3 * r + c] * m->body_inertia[3 * body + c];
  }
  mju_mulMatMatT(out, scaled, rot, 3, 3, 3);
}

// adds the inertia of a point mass `mass` at `d` from the reference point: m (|d|^2 E - d d^T)
void AddPointInertia(mjtNum mass, const mjtNum d[3], mjtNum inertia[9]) {
  const mjtNum d2 = mju_dot3(d, d);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) inertia[3 * r + c] += mass * ((r == c ? d2 : 0.0) - d[r] * d[c]);
  }
}

void AddPayload(const scenario::Payload& payload, int body, mjModel* m) {
  const mjtNum m0 = m->body_mass[body];
  const mjtNum mp = payload.mass_kg;
  const mjtNum total = m0 + mp;
  mjtNum c0[3], c[3], d0[3], dp[3];
  mju_copy3(c0, m->body_ipos + 3 * body);
  for (int i = 0; i < 3; ++i) c[i] = (m0 * c0[i] + mp * payload.p_base[i]) / total;
  mjtNum inertia[9];
  InertiaInBodyAxes(m, body, inertia);
  for (int i = 0; i < 3; ++i) {
    d0[i] = c0[i] - c[i];
    dp[i] = payload.p_base[i] - c[i];
  }
  AddPointInertia(m0, d0, inertia);
  AddPointInertia(mp, dp, inertia);
  // a symmetric positive definite matrix: principal moments and the axes' orientation
  mjtNum eigval[3], eigvec[9], quat[4];
  mju_eig3(eigval, eigvec, quat, inertia);
  m->body_mass[body] = total;
  mju_copy3(m->body_ipos + 3 * body, c);
  mju_copy3(m->body_inertia + 3 * body, eigval);
  mju_copy4(m->body_iquat + 4 * body, quat);
}

void RecomputeSubtreeMasses(mjModel* m) {
  for (int b = 0; b < m->nbody; ++b) m->body_subtreemass[b] = m->body_mass[b];
  for (int b = m->nbody - 1; b > 0; --b) m->body_subtreemass[m->body_parentid[b]] += m->body_subtreemass[b];
}

}  // namespace

void ApplyModelPerturbations(const scenario::PerturbationOptions& p, int base_body, const int* leg_dofs, mjModel* m) {
  if (base_body <= 0 || base_body >= m->nbody) throw std::invalid_argument("model perturbation: no base body");
  m->body_mass[base_body] *= p.base_mass_scale;
  for (int i = 0; i < 3; ++i) {
    m->body_inertia[3 * base_body + i] *= p.base_mass_scale;
    m->body_ipos[3 * base_body + i] += p.base_com_offset_m[i];
  }
  if (p.payload) AddPayload(*p.payload, base_body, m);
  for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] *= p.friction_scale;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (p.joint_damping) m->dof_damping[leg_dofs[j]] = *p.joint_damping;
    if (p.joint_frictionloss) m->dof_frictionloss[leg_dofs[j]] = *p.joint_frictionloss;
  }
  RecomputeSubtreeMasses(m);
  mjData* d = mj_makeData(m);
  mj_setConst(m, d);
  mj_deleteData(d);
}

}  // namespace stride::sim
