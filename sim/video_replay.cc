#include "sim/video_replay.h"

#include <mujoco/mujoco.h>

#include <array>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "hal/robot_types.h"
#include "sim/csv_reader.h"
#include "sim/video_overlay.h"
#include "sim/video_recorder.h"

namespace stride::sim {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// where each sim_log column goes in qpos: the free joint, then the joints by name
struct PoseColumns {
  int base_qpos = 0;
  std::array<int, hal::kNumJoints> joint_qpos{};
};

PoseColumns FindPoseColumns(const mjModel* m) {
  PoseColumns c;
  const int base = mj_name2id(m, mjOBJ_JOINT, "base");
  if (base < 0 || m->jnt_type[base] != mjJNT_FREE)
    throw std::runtime_error("replay: the scene has no free joint 'base'");
  c.base_qpos = m->jnt_qposadr[base];
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, hal::kJointNames[j]);
    if (id < 0) throw std::runtime_error(std::string("replay: the scene has no joint ") + hal::kJointNames[j]);
    c.joint_qpos[j] = m->jnt_qposadr[id];
  }
  return c;
}

void SetPose(const CsvReader& row, const PoseColumns& c, mjData* d) {
  constexpr std::array<const char*, 7> kBase = {"px", "py", "pz", "qw", "qx", "qy", "qz"};
  for (int i = 0; i < 7; ++i) d->qpos[c.base_qpos + i] = row.Number(kBase[i]);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    d->qpos[c.joint_qpos[j]] = row.Number(std::string("q_") + hal::kJointNames[j]);
  }
  d->time = row.Number("t");
}

}  // namespace

ReplayResult ReplayRun(const std::string& run_dir, const ReplayOptions& options) {
  namespace fs = std::filesystem;
  const std::string scene = run_dir + "/scene.xml";
  if (!fs::exists(scene)) throw std::runtime_error(scene + ": no such file (not a run folder?)");
  char error[1000] = "";
  std::unique_ptr<mjModel, ModelDeleter> model(mj_loadXML(scene.c_str(), nullptr, error, sizeof(error)));
  if (!model) throw std::runtime_error(scene + ": " + error);
  const mjModel* m = model.get();
  if (options.video.width > m->vis.global.offwidth || options.video.height > m->vis.global.offheight) {
    throw std::runtime_error("replay: a " + std::to_string(options.video.width) + "x" +
                             std::to_string(options.video.height) + " video does not fit the scene's offscreen buffer");
  }
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  mjData* d = data.get();
  const PoseColumns columns = FindPoseColumns(m);

  CsvReader log;
  const std::string log_path = run_dir + "/sim_log.csv";
  if (!log.Open(log_path)) throw std::runtime_error(log_path + ": no such file");
  bool found = false;
  while (!found && log.Next()) found = log.Number("t") + 1e-9 >= options.from_s;
  if (!found) throw std::runtime_error(log_path + ": no states from t = " + std::to_string(options.from_s) + " s on");
  SetPose(log, columns, d);
  mj_forward(m, d);

  ReplayResult result;
  result.path = options.out_path.empty() ? run_dir + "/video_overlay.mp4" : options.out_path;
  VideoRecorder video(m, d, result.path, options.video);
  OverlayLog overlay;
  if (options.overlay) {
    overlay = OverlayLog::Load(run_dir);
    result.overlay_data = !overlay.empty();
    const FootGeoms feet = FindFootGeoms(m);
    video.set_decoration(
        [&overlay, feet](const mjData* state, mjvScene* s) { AddOverlay(overlay.At(state->time), feet, state, s); });
    // the legend only where there are markers to explain (a stand's video has none)
    if (result.overlay_data) video.set_annotation(DrawOverlayLegend);
  }
  video.set_first_frame_time(options.from_s);
  do {
    if (log.Number("t") > options.to_s + 1e-9) break;
    if (!video.FrameDue(log.Number("t"))) continue;
    SetPose(log, columns, d);
    mj_forward(m, d);
    video.MaybeCapture(m, d);
  } while (log.Next());
  result.frames = video.frames();
  video.Finish();
  return result;
}

}  // namespace stride::sim
