#include "sim/video_overlay_log.h"

#include <algorithm>

#include "sim/csv_reader.h"

namespace stride::sim {
namespace {

constexpr std::array<const char*, 4> kLegs = {"LF", "RF", "LH", "RH"};

int LegIndex(const CsvReader& csv, const std::string& name) {
  for (int leg = 0; leg < 4; ++leg) {
    if (name == kLegs[leg]) return leg;
  }
  csv.Fail("unknown leg '" + name + "'");
}

// the index of the last entry with t <= `t` (-1: none)
template <typename T>
void RequireAscending(const CsvReader& csv, const std::vector<T>& v) {
  if (v.size() > 1 && v[v.size() - 1].t < v[v.size() - 2].t) csv.Fail("'t' goes back in time");
}

template <typename T>
long LastAtOrBefore(const std::vector<T>& v, double t) {
  const auto it = std::upper_bound(v.begin(), v.end(), t, [](double x, const T& e) { return x < e.t; });
  return static_cast<long>(it - v.begin()) - 1;
}

}  // namespace

OverlayLog OverlayLog::Load(const std::string& run_dir) {
  OverlayLog log;
  CsvReader csv;
  if (csv.Open(run_dir + "/planner_footholds.csv")) {
    while (csv.Next()) {
      log.footholds_.push_back({csv.Number("t"),
                                LegIndex(csv, csv.Text("leg")),
                                {csv.Number("target_x"), csv.Number("target_y"), csv.Number("target_z")}});
      RequireAscending(csv, log.footholds_);
    }
  }
  CsvReader support;
  if (support.Open(run_dir + "/planner_support.csv")) {
    while (support.Next()) {
      Phase p{support.Number("t"), support.Number("t_start"), support.Number("duration"), {}, {}};
      for (int leg = 0; leg < 4; ++leg) {
        const std::string l = kLegs[leg];
        p.stance[leg] = support.Number(l + "_stance") != 0.0;
        p.foot[leg] = {support.Number(l + "_x"), support.Number(l + "_y"), support.Number(l + "_z")};
      }
      log.phases_.push_back(p);
      RequireAscending(support, log.phases_);
    }
  }
  CsvReader ticks;
  if (ticks.Open(run_dir + "/controller_ticks.csv")) {
    while (ticks.Next()) {
      Tick k{ticks.Number("t"), {}};
      for (int leg = 0; leg < 4; ++leg) {
        const std::string column = std::string(kLegs[leg]) + "_contact";
        k.contact[leg] = ticks.Text(column).empty()    ? ContactEstimate::kUnknown
                         : ticks.Number(column) != 0.0 ? ContactEstimate::kContact
                                                       : ContactEstimate::kNoContact;
      }
      log.ticks_.push_back(k);
      RequireAscending(ticks, log.ticks_);
    }
  }
  return log;
}

OverlayState OverlayLog::At(double t) const {
  OverlayState s;
  // footholds: the rows of the latest cycle at or before t
  const long latest = LastAtOrBefore(footholds_, t);
  for (long i = latest; i >= 0 && footholds_[i].t == footholds_[latest].t; --i) {
    s.foothold[footholds_[i].leg] = footholds_[i].target;
  }
  // support: the phase of the latest cycle that covers t (past the horizon: its last)
  const long last = LastAtOrBefore(phases_, t);
  if (last >= 0) {
    const double cycle = phases_[last].t;
    long first = last;
    while (first > 0 && phases_[first - 1].t == cycle) --first;
    long chosen = last;
    for (long i = first; i <= last; ++i) {
      if (t < cycle + phases_[i].t_start + phases_[i].duration) {
        chosen = i;
        break;
      }
    }
    s.support_stance = phases_[chosen].stance;
    s.support_foot = phases_[chosen].foot;
  }
  const long tick = LastAtOrBefore(ticks_, t);
  if (tick >= 0) s.contact = ticks_[tick].contact;
  return s;
}

}  // namespace stride::sim
