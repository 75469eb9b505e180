#include "terrain_scenes/scene_generator.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "terrain_scenes/terrain_texture.h"

namespace stride::scenes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// fixed formatting so the text does not depend on locale or stream state
std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

std::string V3(double a, double b, double c) { return F(a) + " " + F(b) + " " + F(c); }

// a static terrain box: centre, half sizes, and a yaw / pitch rotation
void Box(std::ostringstream& out, const std::string& name, double x, double y, double z,
         double hx, double hy, double hz, double yaw = 0.0, double pitch = 0.0) {
  out << "    <geom name=\"" << name << "\" class=\"terrain\" type=\"box\" pos=\"" << V3(x, y, z)
      << "\" size=\"" << V3(hx, hy, hz) << "\"";
  if (yaw != 0.0 || pitch != 0.0) {
    // R = Rz(yaw) Ry(pitch): quaternion product qz * qy
    const double cz = std::cos(0.5 * yaw), sz = std::sin(0.5 * yaw);
    const double cy = std::cos(0.5 * pitch), sy = std::sin(0.5 * pitch);
    out << " quat=\"" << F(cz * cy) << " " << F(-sz * sy) << " " << F(cz * sy) << " " << F(sz * cy)
        << "\"";
  }
  out << "/>\n";
}

// An up step in the frame of its edge: the edge line is {p : p . (cos yaw, sin yaw) =
// distance}, the block lies beyond it (away from the origin) and its top is at `height`
// on the edge, rising away from it by `incline`.
void UpStepGeoms(std::ostringstream& out, double height, double distance, double width,
                 double length, double yaw, double incline) {
  const double c = std::cos(yaw), sn = std::sin(yaw);
  if (incline == 0.0) {
    const double hz = 0.5 * height;
    const double ax = distance + 0.5 * length;
    // a flat-topped box is the same box turned by pi: the smallest yaw keeps the file plain
    Box(out, "step", ax * c, ax * sn, hz, 0.5 * length, 0.5 * width, hz, std::remainder(yaw, kPi));
    return;
  }
  // inclined top: a thick slab pitched about the edge line, its top face through the edge
  const double thickness = height + length * std::abs(std::sin(incline)) + 0.2;
  const double half_l = 0.5 * length;
  // slab-frame centre relative to the edge point: (+half_l, 0, -thickness/2) then pitch
  // (rotation about y by -incline raises the far side for incline > 0)
  const double pitch = -incline;
  const double dx = half_l * std::cos(pitch) + (-0.5 * thickness) * std::sin(pitch);
  const double dz = -half_l * std::sin(pitch) + (-0.5 * thickness) * std::cos(pitch);
  const double px = distance + dx;
  Box(out, "step", px * c, px * sn, height + dz, half_l, 0.5 * width, 0.5 * thickness, yaw, pitch);
}

void StepGeoms(std::ostringstream& out, const StepParams& s, double yaw, double incline) {
  if (s.direction == Direction::kUp) {
    UpStepGeoms(out, s.height, s.distance, s.width, s.length, yaw, incline);
    return;
  }
  // down: the same block turned round about the edge line (yaw + pi, distance -> -distance
  // describe the same line), so it lies on the origin's side and its top rises towards
  // the origin for incline > 0
  UpStepGeoms(out, s.height, -s.distance, s.width, s.length, yaw + kPi, incline);
}

void RubbleGeoms(std::ostringstream& out, const RubbleParams& r, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(r.x_min, r.x_max), uy(r.y_min, r.y_max),
      us(r.size_min, r.size_max), uh(r.height_min, r.height_max), uyaw(-kPi, kPi);
  for (int i = 0; i < r.count; ++i) {
    const double x = ux(rng), y = uy(rng), sx = us(rng), sy = us(rng), h = uh(rng),
                 yaw = uyaw(rng);
    Box(out, "rubble_" + std::to_string(i), x, y, 0.5 * h, 0.5 * sx, 0.5 * sy, 0.5 * h, yaw);
  }
}

void StairsGeoms(std::ostringstream& out, const StairsParams& s) {
  // each tread is a full-height block from the ground, so there are no gaps under it
  if (s.direction == Direction::kUp) {
    for (int i = 0; i < s.count; ++i) {
      const double top = (i + 1) * s.rise;
      const bool last = (i + 1 == s.count);
      const double length = last ? s.landing : s.run;
      const double x0 = s.distance + i * s.run;
      Box(out, "stair_" + std::to_string(i), x0 + 0.5 * length, 0.0, 0.5 * top, 0.5 * length,
          0.5 * s.width, 0.5 * top);
    }
    return;
  }
  // down: the landing ends at the first edge, then the treads, each one rise lower
  if (s.landing > 0.0) {
    const double top = s.count * s.rise;
    Box(out, "stair_landing", s.distance - 0.5 * s.landing, 0.0, 0.5 * top, 0.5 * s.landing,
        0.5 * s.width, 0.5 * top);
  }
  for (int i = 1; i < s.count; ++i) {
    const double top = (s.count - i) * s.rise;
    const double x0 = s.distance + (i - 1) * s.run;
    Box(out, "stair_" + std::to_string(i - 1), x0 + 0.5 * s.run, 0.0, 0.5 * top, 0.5 * s.run,
        0.5 * s.width, 0.5 * top);
  }
}

}  // namespace

std::string GenerateSceneXml(const SceneParams& p, const std::string& robot_include) {
  std::ostringstream out;
  out << "<!-- generated by stride terrain_scenes: type " << ToString(p.type) << ", seed "
      << p.seed << "; do not edit -->\n";
  out << "<mujoco model=\"stride_" << ToString(p.type) << "\">\n";
  out << "  <include file=\"" << robot_include << "\"/>\n";
  out << "  <statistic extent=\"" << F(kStatisticExtent) << "\" center=\"0 0 0.5\"/>\n";
  out << "  <visual>\n"
      << "    <global offwidth=\"" << p.offscreen_width << "\" offheight=\"" << p.offscreen_height
      << "\"/>\n"
      << "    <quality shadowsize=\"2048\" offsamples=\"0\"/>\n"
      << "    <map znear=\"" << F(kMapZnear) << "\" zfar=\"" << F(kMapZfar) << "\"/>\n"
      << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\"/>\n"
      << "  </visual>\n";
  out << "  <asset>\n"
      << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.6 0.75 0.9\" "
         "rgb2=\"0.95 0.95 1\" width=\"64\" height=\"64\"/>\n"
      << "    <texture name=\"terrain\" type=\"2d\" file=\"" << kTextureFile << "\"/>\n"
      << "    <material name=\"terrain\" texture=\"terrain\" texuniform=\"true\" "
         "texrepeat=\"1 1\" reflectance=\"0\"/>\n"
      << "  </asset>\n";
  out << "  <default>\n"
      << "    <default class=\"terrain\">\n"
      << "      <geom group=\"0\" contype=\"0\" conaffinity=\"1\" condim=\"3\" friction=\"0.8 0.02 0.01\" "
         "material=\"terrain\"/>\n"
      << "    </default>\n"
      << "  </default>\n";
  out << "  <worldbody>\n"
      << "    <light name=\"sun\" pos=\"2 -2 6\" dir=\"-0.3 0.3 -1\" directional=\"true\" "
         "castshadow=\"true\" diffuse=\"0.6 0.6 0.6\"/>\n"
      << "    <geom name=\"ground\" class=\"terrain\" type=\"plane\" size=\"25 25 0.1\"/>\n";
  switch (p.type) {
    case TerrainType::kFlat: break;
    case TerrainType::kStep: StepGeoms(out, p.step, 0.0, 0.0); break;
    case TerrainType::kSlantedStep:
      StepGeoms(out, p.slanted_step.step, p.slanted_step.angle_deg * kPi / 180.0,
                p.slanted_step.incline_deg * kPi / 180.0);
      break;
    case TerrainType::kRubble: RubbleGeoms(out, p.rubble, p.seed); break;
    case TerrainType::kStairs: StairsGeoms(out, p.stairs); break;
  }
  out << "  </worldbody>\n</mujoco>\n";
  return out.str();
}

std::string WriteScene(const SceneParams& params, const std::string& dir,
                       const std::string& robot_model_path) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path robot = fs::weakly_canonical(fs::absolute(robot_model_path));
  const fs::path base = fs::weakly_canonical(fs::absolute(dir));
  const std::string include = fs::relative(robot, base).generic_string();
  const fs::path scene = base / "scene.xml";
  const fs::path texture = base / kTextureFile;
  // fast PNG compression: the file is a per-run artefact, size matters less than time
  if (!cv::imwrite(texture.string(), MakeTerrainTexture(params.seed),
                   {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error(texture.string() + ": cannot write terrain texture");
  }
  std::ofstream out(scene);
  out << GenerateSceneXml(params, include);
  out.close();
  if (!out) throw std::runtime_error(scene.string() + ": cannot write scene");
  return scene.string();
}

}  // namespace stride::scenes
