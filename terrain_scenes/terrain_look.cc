#include "terrain_scenes/terrain_look.h"

#include <algorithm>
#include <cmath>

namespace stride::scenes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// tints (linear RGB) chosen against the robot's orange base, grey links and red drives
constexpr const char* kRubbleRgba[kRubbleTints] = {
    "0.55 0.38 0.62 1", "0.32 0.62 0.46 1", "0.78 0.58 0.32 1",
    "0.36 0.52 0.74 1", "0.68 0.34 0.34 1", "0.54 0.62 0.28 1",
};

std::string Material(LookTint tint) { return tint == LookTint::kTreadA ? "look_tread_a" : "look_tread_b"; }

}  // namespace

std::string TerrainLook::Assets() {
  std::string out =
      "    <texture name=\"look_checker\" type=\"2d\" builtin=\"checker\" rgb1=\"0.74 0.74 0.72\" "
      "rgb2=\"0.56 0.56 0.54\" width=\"512\" height=\"512\"/>\n"
      // texuniform: one texture (2 x 2 squares) per metre
      "    <material name=\"look_ground\" texture=\"look_checker\" texuniform=\"true\" texrepeat=\"1 1\" "
      "specular=\"0.1\" reflectance=\"0\"/>\n"
      "    <material name=\"look_tread_a\" rgba=\"0.30 0.52 0.80 1\" specular=\"0.1\"/>\n"
      "    <material name=\"look_tread_b\" rgba=\"0.52 0.72 0.92 1\" specular=\"0.1\"/>\n"
      "    <material name=\"look_riser\" rgba=\"0.10 0.18 0.34 1\" specular=\"0.1\"/>\n"
      "    <material name=\"look_nosing\" rgba=\"0.96 0.80 0.12 1\" specular=\"0.1\"/>\n";
  for (int i = 0; i < kRubbleTints; ++i) {
    out += "    <material name=\"look_rubble_tint_" + std::to_string(i) + "\" rgba=\"" + kRubbleRgba[i] +
           "\" specular=\"0.1\"/>\n";
  }
  return out;
}

std::string TerrainLook::DefaultClass() {
  return "    <default class=\"terrain_look\">\n"
         "      <geom group=\"" +
         std::to_string(kLookGeomGroup) +
         "\" contype=\"0\" conaffinity=\"0\"/>\n"
         "    </default>\n";
}

void TerrainLook::Write(const TerrainBox& box, const std::string& material) {
  out_ << "    <geom name=\"" << box.name << "\" class=\"terrain_look\"" << BoxAttributes(box) << " material=\""
       << material << "\"/>\n";
}

void TerrainLook::Twin(const TerrainBox& box, LookTint tint) {
  TerrainBox twin = box;
  twin.name = "look_" + box.name;
  Write(twin, Material(tint));
}

void TerrainLook::RubbleTwin(const TerrainBox& box, int index) {
  TerrainBox twin = box;
  twin.name = "look_" + box.name;
  Write(twin, "look_rubble_tint_" + std::to_string(index % kRubbleTints));
}

void TerrainLook::Edge(const TerrainBox& box, double exposed_height) {
  const double t = kEdgeStripThickness;
  const double exposed = std::clamp(exposed_height, 0.0, 2.0 * box.hz);
  auto strip = [&](const std::string& suffix, double bx, double bz, double hx, double hz) {
    TerrainBox s = box;
    s.name = "look_" + box.name + suffix;
    const auto p = box.ToWorld(bx, 0.0, bz);
    s.x = p[0], s.y = p[1], s.z = p[2];
    s.hx = hx, s.hz = hz;
    // a level strip turned by pi is the same strip: the smallest yaw keeps the file plain
    if (s.pitch == 0.0) s.yaw = std::remainder(s.yaw, kPi);
    return s;
  };
  // the panel lies on the face, t in front of it; the nosing on the top, over the panel too
  Write(strip("_riser", -box.hx - 0.5 * t, box.hz - 0.5 * exposed, 0.5 * t, 0.5 * exposed), "look_riser");
  Write(strip("_nosing", -box.hx + 0.5 * (kNosingWidth - t), box.hz + 0.5 * t, 0.5 * (kNosingWidth + t), 0.5 * t),
        "look_nosing");
}

std::string TerrainLook::Geoms() const {
  return "    <geom name=\"look_ground\" class=\"terrain_look\" type=\"plane\" size=\"25 25 0.1\" "
         "material=\"look_ground\"/>\n" +
         out_.str();
}

}  // namespace stride::scenes
