#include "tools/runner/map_drift_metrics.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tools/runner/metrics.h"

namespace stride::runner {
namespace {

// a CSV with text columns: every cell as text
struct TextTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
};

TextTable ReadTextCsv(const std::string& path) {
  TextTable t;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return t;
  const auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  t.columns = split(line);
  while (std::getline(in, line)) {
    std::vector<std::string> row = split(line);
    if (row.size() == t.columns.size()) t.rows.push_back(std::move(row));
  }
  return t;
}

struct Stats {
  int n = 0;
  double sum = 0.0, sum2 = 0.0, max_abs = 0.0;
  void Add(double e) {
    ++n;
    sum += e;
    sum2 += e * e;
    max_abs = std::max(max_abs, std::abs(e));
  }
  double rms() const { return n ? std::sqrt(sum2 / n) : 0.0; }
  double mean() const { return n ? sum / n : 0.0; }
};

// the row of `s` whose t is nearest `time` (s sorted by t, non-empty)
const std::vector<double>& Nearest(const Series& s, int t, double time) {
  const auto it = std::lower_bound(s.rows.begin(), s.rows.end(), time,
                                   [t](const std::vector<double>& r, double v) { return r[t] < v; });
  if (it == s.rows.end()) return s.rows.back();
  if (it == s.rows.begin()) return *it;
  const auto before = std::prev(it);
  return std::abs((*it)[t] - time) < std::abs((*before)[t] - time) ? *it : *before;
}

// the terrain height at world (x, y) by a ray from above (geom group 0: the terrain)
struct TerrainRay {
  explicit TerrainRay(const std::string& scene_path) {
    char error[1000] = "";
    model = mj_loadXML(scene_path.c_str(), nullptr, error, sizeof(error));
    if (!model) return;
    data = mj_makeData(model);
    mj_forward(model, data);
  }
  ~TerrainRay() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
  double HeightAt(double x, double y) const {
    const mjtNum from[3] = {x, y, 10.0}, down[3] = {0, 0, -1};
    const mjtByte terrain_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
    int geom = -1;
    const double d = mj_ray(model, data, from, down, terrain_only, 1, -1, &geom);
    return d < 0 ? NAN : 10.0 - d;
  }
  mjModel* model = nullptr;
  mjData* data = nullptr;
};

}  // namespace

MapDriftAccuracy ComputeMapDriftAccuracy(const std::string& run_dir, const Series& truth, const Series& ticks,
                                         double from_s, double foot_radius_m) {
  MapDriftAccuracy a;
  const std::string drift_path = run_dir + "/map_drift.csv";
  if (!std::filesystem::exists(drift_path)) {
    a.not_scored = "no map_drift.csv (no depth camera)";
    return a;
  }
  std::ifstream summary_in(run_dir + "/controller_summary.json");
  if (summary_in) {
    const nlohmann::json summary = nlohmann::json::parse(summary_in, nullptr, false);
    if (summary.is_object() && summary.contains("map_drift_correction")) {
      a.correction = summary["map_drift_correction"].get<bool>();
    }
  }
  // the map under the stance feet
  const Series drift = ReadCsv(drift_path);
  if (!drift.rows.empty()) {
    const int t = drift.Column("t");
    const char* legs[] = {"lf", "rf", "lh", "rh"};
    Stats feet;
    for (const auto& r : drift.rows) {
      if (r[t] < from_s) continue;
      for (const char* leg : legs) {
        const double residual = r[drift.Column(std::string("residual_") + leg + "_m")];
        const int use = static_cast<int>(r[drift.Column(std::string("use_") + leg)]);
        if (std::isfinite(residual) && (use == 0 || use == 4)) feet.Add(residual);  // used or gated
      }
    }
    a.foot_samples = feet.n;
    a.foot_map_error_rms_m = feet.rms();
    a.foot_map_error_mean_m = feet.mean();
    a.foot_map_error_max_m = feet.max_abs;
    a.final_offset_m = drift.rows.back()[drift.Column("offset_m")];
  }
  // the planned footholds against the scene
  const TextTable footholds = ReadTextCsv(run_dir + "/planner_footholds.csv");
  if (footholds.rows.empty() || truth.rows.empty() || ticks.rows.empty()) return a;
  const TerrainRay terrain(run_dir + "/scene.xml");
  if (!terrain.model) return a;
  const int ft = footholds.Column("t"), fx = footholds.Column("target_x"), fy = footholds.Column("target_y"),
            fz = footholds.Column("target_z"), placement = footholds.Column("placement");
  const int tt = truth.Column("t"), px = truth.Column("px"), py = truth.Column("py"), pz = truth.Column("pz");
  const int kt = ticks.Column("t"), ex = ticks.Column("est_px"), ey = ticks.Column("est_py"),
            ez = ticks.Column("est_pz");
  if (ft < 0 || fx < 0 || fy < 0 || fz < 0 || placement < 0) return a;
  Stats holds;
  for (const auto& r : footholds.rows) {
    const std::string& place = r[placement];
    if (place != "safe" && place != "moved_to_safe" && place != "unsafe") continue;
    const double time = std::strtod(r[ft].c_str(), nullptr);
    if (time < from_s) continue;
    const std::vector<double>& est = Nearest(ticks, kt, time);
    const std::vector<double>& tru = Nearest(truth, tt, time);
    const Eigen::Vector3d error(est[ex] - tru[px], est[ey] - tru[py], est[ez] - tru[pz]);
    const Eigen::Vector3d target(std::strtod(r[fx].c_str(), nullptr), std::strtod(r[fy].c_str(), nullptr),
                                 std::strtod(r[fz].c_str(), nullptr));
    const Eigen::Vector3d world = target - error;
    const double h = terrain.HeightAt(world.x(), world.y());
    if (!std::isfinite(h) || !world.allFinite()) continue;
    holds.Add(world.z() - foot_radius_m - h);
  }
  a.footholds = holds.n;
  a.foothold_height_error_rms_m = holds.rms();
  a.foothold_height_error_mean_m = holds.mean();
  a.foothold_height_error_max_m = holds.max_abs;
  return a;
}

}  // namespace stride::runner
