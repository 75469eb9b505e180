#include "sim/video_overlay.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace stride::sim {
namespace {

constexpr std::array<const char*, 4> kFootNames = {"LF_foot", "RF_foot", "LH_foot", "RH_foot"};
constexpr double kSupportBarWidth = 0.008;  // m
constexpr double kContactBallScale = 1.7;   // x the foot's radius

mjvGeom* NextGeom(mjvScene* scene) {
  if (scene->ngeom >= scene->maxgeom) return nullptr;
  mjvGeom* g = scene->geoms + scene->ngeom;
  ++scene->ngeom;
  return g;
}

void Decor(mjvGeom* g) {
  g->category = mjCAT_DECOR;
  g->objtype = mjOBJ_UNKNOWN;
  g->objid = -1;
  g->segid = -1;
}

cv::Scalar Rgb(const float rgba[4]) { return {255.0 * rgba[0], 255.0 * rgba[1], 255.0 * rgba[2]}; }

}  // namespace

FootGeoms FindFootGeoms(const mjModel* model) {
  FootGeoms feet;
  for (int leg = 0; leg < 4; ++leg) {
    feet.id[leg] = mj_name2id(model, mjOBJ_GEOM, kFootNames[leg]);
    if (feet.id[leg] < 0)
      throw std::runtime_error(std::string("video overlay: the model has no geom ") + kFootNames[leg]);
  }
  feet.radius = model->geom_size[3 * feet.id[0]];
  return feet;
}

int AddOverlay(const OverlayState& state, const FootGeoms& feet, const mjData* data, mjvScene* scene) {
  const int before = scene->ngeom;
  const mjtNum identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // footholds: foot centres; the disc lies on the ground, a foot radius below
  for (const auto& f : state.foothold) {
    if (!f) continue;
    mjvGeom* g = NextGeom(scene);
    if (!g) break;
    const mjtNum size[3] = {kFootholdDiscRadius, kFootholdDiscRadius, 0.003};
    const mjtNum pos[3] = {(*f)[0], (*f)[1], (*f)[2] - feet.radius + 0.004};
    mjv_initGeom(g, mjGEOM_CYLINDER, size, pos, identity, kFootholdRgba);
    Decor(g);
  }
  // support polygon: the stance feet going round the body (LF, RF, RH, LH)
  constexpr std::array<int, 4> kAround = {0, 1, 3, 2};
  std::array<int, 4> corners{};
  int n = 0;
  for (const int leg : kAround) {
    if (state.support_stance[leg]) corners[n++] = leg;
  }
  const int bars = n == 2 ? 1 : (n >= 3 ? n : 0);
  for (int i = 0; i < bars; ++i) {
    const auto& a = state.support_foot[corners[i]];
    const auto& b = state.support_foot[corners[(i + 1) % n]];
    mjvGeom* g = NextGeom(scene);
    if (!g) break;
    mjv_initGeom(g, mjGEOM_CAPSULE, nullptr, nullptr, nullptr, kSupportRgba);
    mjv_makeConnector(g, mjGEOM_CAPSULE, kSupportBarWidth, a[0], a[1], a[2] - feet.radius + 0.004, b[0], b[1],
                      b[2] - feet.radius + 0.004);
    Decor(g);
  }
  // contact estimate: a ball around each foot where it is
  for (int leg = 0; leg < 4; ++leg) {
    if (state.contact[leg] == ContactEstimate::kUnknown) continue;
    mjvGeom* g = NextGeom(scene);
    if (!g) break;
    const mjtNum r = kContactBallScale * feet.radius;
    const mjtNum size[3] = {r, r, r};
    mjv_initGeom(g, mjGEOM_SPHERE, size, data->geom_xpos + 3 * feet.id[leg], identity,
                 state.contact[leg] == ContactEstimate::kContact ? kContactRgba : kNoContactRgba);
    Decor(g);
  }
  return scene->ngeom - before;
}

LegendBox DrawOverlayLegend(std::uint8_t* rgb, int width, int height) {
  const int row = std::max(14, height / 22);
  const int pad = row / 3;
  const double font_scale = row / 36.0;
  const int thickness = std::max(1, row / 20);
  struct Entry {
    const char* label;
    const float* rgba;
    enum { kDisc, kBar, kBall } kind;
  };
  const std::array<Entry, 4> entries = {{{"planned foothold", kFootholdRgba, Entry::kDisc},
                                         {"support polygon", kSupportRgba, Entry::kBar},
                                         {"contact (estimate)", kContactRgba, Entry::kBall},
                                         {"no contact (estimate)", kNoContactRgba, Entry::kBall}}};
  int text_width = 0;
  for (const Entry& e : entries) {
    int baseline = 0;
    text_width = std::max(text_width,
                          cv::getTextSize(e.label, cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline).width);
  }
  LegendBox box;
  box.x = pad;
  box.y = pad;
  box.width = std::min(width - box.x, pad + row + pad + text_width + pad);
  box.height = std::min(height - box.y, pad + static_cast<int>(entries.size()) * row + pad);
  if (box.width <= 0 || box.height <= 0) return {};
  cv::Mat frame(height, width, CV_8UC3, rgb);
  cv::Mat panel = frame(cv::Rect(box.x, box.y, box.width, box.height));
  panel *= 0.35;  // darkened, the scene still faintly behind it
  // draw on the panel only: a label too long for a narrow frame is cut at its edge
  for (int i = 0; i < static_cast<int>(entries.size()); ++i) {
    const Entry& e = entries[i];
    const cv::Point swatch(pad + row / 2, pad + i * row + row / 2);
    const cv::Scalar colour = Rgb(e.rgba);
    switch (e.kind) {
      case Entry::kDisc:  // the foothold disc seen from the side: a flat ellipse
        cv::ellipse(panel, swatch, cv::Size(row * 2 / 5, row / 5), 0, 0, 360, colour, cv::FILLED, cv::LINE_AA);
        break;
      case Entry::kBar:
        cv::line(panel, swatch - cv::Point(row * 2 / 5, 0), swatch + cv::Point(row * 2 / 5, 0), colour,
                 std::max(2, row / 6), cv::LINE_AA);
        break;
      case Entry::kBall: cv::circle(panel, swatch, row * 3 / 10, colour, cv::FILLED, cv::LINE_AA); break;
    }
    cv::putText(panel, e.label, cv::Point(pad + row + pad, pad + i * row + row * 7 / 10), cv::FONT_HERSHEY_SIMPLEX,
                font_scale, cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
  }
  return box;
}

}  // namespace stride::sim
