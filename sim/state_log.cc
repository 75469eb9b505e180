#include "sim/state_log.h"

#include <stdexcept>

namespace stride::sim {

StateLog::StateLog(const std::string& path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path + ": cannot open log for writing");
  std::fprintf(file_, "t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz");
  for (const char* j : hal::kJointNames) std::fprintf(file_, ",q_%s", j);
  for (const char* j : hal::kJointNames) std::fprintf(file_, ",qd_%s", j);
  for (const char* j : hal::kJointNames) std::fprintf(file_, ",tau_%s", j);
  for (const char* l : hal::kLegNames) std::fprintf(file_, ",contact_%s", l);
  for (const char* l : hal::kLegNames) std::fprintf(file_, ",fn_%s", l);
  std::fprintf(file_, ",body_contact,command_seq,command_age,watchdog_joints,controller_lost\n");
}

StateLog::~StateLog() {
  if (file_) std::fclose(file_);
}

void StateLog::Append(double t, const hal::RobotState& s, const LogExtras& e) {
  const auto& g = s.truth;
  std::fprintf(file_, "%.9g", t);
  for (double v : g.p_world_base) std::fprintf(file_, ",%.9g", v);
  for (double v : g.quat_world_base) std::fprintf(file_, ",%.9g", v);
  for (double v : g.v_world_base) std::fprintf(file_, ",%.9g", v);
  for (double v : g.omega_base) std::fprintf(file_, ",%.9g", v);
  for (double v : s.q) std::fprintf(file_, ",%.9g", v);
  for (double v : s.qd) std::fprintf(file_, ",%.9g", v);
  for (double v : s.tau) std::fprintf(file_, ",%.9g", v);
  for (auto c : g.foot_contact) std::fprintf(file_, ",%d", static_cast<int>(c));
  for (double v : g.foot_normal_force) std::fprintf(file_, ",%.9g", v);
  std::fprintf(file_, ",%d,%llu,%.9g,%d,%d\n", e.body_contact, static_cast<unsigned long long>(e.command_sequence),
               e.command_age_s, e.watchdog_joints, e.controller_lost ? 1 : 0);
}

}  // namespace stride::sim
