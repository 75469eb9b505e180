#include "app/run_log.h"

#include <cstdio>

#include "common/json_file.h"
#include "foothold/foothold_generator.h"

namespace stride::app {
namespace {

constexpr const char* kLegNames[4] = {"LF", "RF", "LH", "RH"};
const char* const kCorrections[3] = {"none", "gaussian", "step_over"};
const char* const kPlacements[5] = {"blind", "safe", "moved_to_safe", "unsafe", "unknown_height"};

// appends one formatted line (lines are short: a fixed buffer is enough)
template <typename... Args>
void Line(std::string& out, const char* format, Args... args) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof(buf), format, args...);
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof(buf) - 1)));
}

const char* Name(const char* const* names, int count, int index) {
  return index >= 0 && index < count ? names[index] : "?";
}

}  // namespace

const char* ToString(ContactEventKind kind) {
  switch (kind) {
    case ContactEventKind::kLiftoff: return "liftoff";
    case ContactEventKind::kTouchdown: return "touchdown";
    case ContactEventKind::kEarlyTouchdown: return "early_touchdown";
    case ContactEventKind::kLateTouchdown: return "late_touchdown";
    case ContactEventKind::kMissedTouchdown: return "missed_touchdown";
  }
  return "?";
}

void WriteFootholdLog(const std::string& path, const std::vector<FootholdRecord>& records) {
  std::string out =
      "t,leg,lip_x,lip_y,corrected_x,corrected_y,qp_x,qp_y,target_x,target_y,target_z,correction,"
      "edge_x,edge_y,placement,swing_terrain_max,edge_switch,pair_rise\n";
  for (const auto& r : records) {
    Line(out, "%.4f,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%s,%.4f,%s,%.4f\n", r.t,
         kLegNames[r.leg & 3], r.lip[0], r.lip[1], r.corrected[0], r.corrected[1], r.qp[0], r.qp[1], r.target[0],
         r.target[1], r.target[2], Name(kCorrections, 3, r.correction), r.edge[0], r.edge[1],
         Name(kPlacements, 5, r.placement), r.swing_terrain_max,
         foothold::ToString(static_cast<foothold::EdgeSwitch>(r.edge_switch)), r.pair_rise);
  }
  common::WriteFileAtomically(path, out);
}

void WritePlanLog(const std::string& path, const std::vector<PlanSampleRecord>& records) {
  std::string out = "t,tau,com_x,com_y,com_z,zmp_x,zmp_y,yaw,pitch,roll\n";
  for (const auto& r : records) {
    Line(out, "%.4f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f\n", r.t, r.tau, r.com[0], r.com[1], r.com[2], r.zmp[0],
         r.zmp[1], r.ypr[0], r.ypr[1], r.ypr[2]);
  }
  common::WriteFileAtomically(path, out);
}

void WriteSupportLog(const std::string& path, const std::vector<SupportRecord>& records) {
  std::string out = "t,t_start,duration";
  for (const char* leg : kLegNames) {
    Line(out, ",%s_stance,%s_x,%s_y,%s_z", leg, leg, leg, leg);
  }
  out += "\n";
  for (const auto& r : records) {
    Line(out, "%.4f,%.4f,%.4f", r.t, r.t_start, r.duration);
    for (int leg = 0; leg < 4; ++leg) {
      Line(out, ",%d,%.4f,%.4f,%.4f", r.stance[leg] ? 1 : 0, r.foot[leg][0], r.foot[leg][1], r.foot[leg][2]);
    }
    out += "\n";
  }
  common::WriteFileAtomically(path, out);
}

void WriteTickLog(const std::string& path, const std::vector<TickRecord>& records) {
  std::string out = "t,com_ref_x,com_ref_y,com_ref_z,com_x,com_y,com_z,yaw_ref,pitch_ref,roll_ref,yaw,pitch,roll";
  for (const char* leg : kLegNames) Line(out, ",%s_reach_foot", leg);
  for (const char* leg : kLegNames) Line(out, ",%s_stance", leg);
  for (const char* leg : kLegNames) Line(out, ",%s_contact", leg);
  for (const char* leg : kLegNames) Line(out, ",%s_force", leg);
  out += ",est_px,est_py,est_pz,est_vx,est_vy,est_vz\n";
  for (const auto& r : records) {
    Line(out, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f", r.t, r.com_ref[0], r.com_ref[1],
         r.com_ref[2], r.com[0], r.com[1], r.com[2], r.ypr_ref[0], r.ypr_ref[1], r.ypr_ref[2], r.ypr[0], r.ypr[1],
         r.ypr[2]);
    for (int leg = 0; leg < 4; ++leg) Line(out, ",%.4f", r.reach_foot[leg]);
    for (int leg = 0; leg < 4; ++leg) Line(out, ",%d", r.stance[leg]);
    for (int leg = 0; leg < 4; ++leg) {
      if (r.contact[leg] == 255) {
        out += ",";
      } else {
        Line(out, ",%d", r.contact[leg]);
      }
    }
    for (int leg = 0; leg < 4; ++leg) Line(out, ",%.1f", r.foot_force[leg]);
    for (float v : r.p_base) Line(out, ",%.5f", v);
    for (float v : r.v_base) Line(out, ",%.5f", v);
    out += "\n";
  }
  common::WriteFileAtomically(path, out);
}

void WriteContactEventLog(const std::string& path, const std::vector<ContactEventRecord>& records) {
  std::string out = "t,leg,event,foot_x,foot_y,foot_z\n";
  for (const auto& r : records) {
    Line(out, "%.4f,%s,%s,%.4f,%.4f,%.4f\n", r.t, kLegNames[r.leg & 3], ToString(r.kind), r.foot[0], r.foot[1],
         r.foot[2]);
  }
  common::WriteFileAtomically(path, out);
}

void WriteTimingLog(const std::string& path, const std::vector<double>& tick_us, const std::vector<double>& wbc_us,
                    const std::vector<double>& planner_cycle_ms) {
  std::string out = "kind,duration_us\n";
  for (double us : tick_us) Line(out, "tick,%.3f\n", us);
  for (double us : wbc_us) Line(out, "wbc,%.3f\n", us);
  for (double ms : planner_cycle_ms) Line(out, "planner_cycle,%.3f\n", ms * 1e3);
  common::WriteFileAtomically(path, out);
}

}  // namespace stride::app
