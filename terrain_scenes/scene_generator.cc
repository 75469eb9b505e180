#include "terrain_scenes/scene_generator.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "terrain_scenes/terrain_box.h"
#include "terrain_scenes/terrain_look.h"
#include "terrain_scenes/terrain_texture.h"

namespace stride::scenes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// a static terrain box that collides (class terrain)
void Collision(std::ostringstream& out, const TerrainBox& box) {
  out << "    <geom name=\"" << box.name << "\" class=\"terrain\"" << BoxAttributes(box) << "/>\n";
}

// An up step in the frame of its edge: the edge line is {p : p . (cos yaw, sin yaw) =
// distance}, the block lies beyond it (away from the origin) and its top is at `height`
// on the edge, rising away from it by `incline`.
void UpStepGeoms(std::ostringstream& out, TerrainLook& look, double height, double distance, double width,
                 double length, double yaw, double incline) {
  const double c = std::cos(yaw), sn = std::sin(yaw);
  if (incline == 0.0) {
    const double hz = 0.5 * height;
    const double ax = distance + 0.5 * length;
    // the edge is the block's -x face at this yaw
    const TerrainBox edge_frame{"step", ax * c, ax * sn, hz, 0.5 * length, 0.5 * width, hz, yaw};
    // a flat-topped box is the same box turned by pi: the smallest yaw keeps the file plain
    TerrainBox block = edge_frame;
    block.yaw = std::remainder(yaw, kPi);
    Collision(out, block);
    look.Twin(block, LookTint::kTreadA);
    look.Edge(edge_frame, height);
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
  const TerrainBox slab{"step", px * c, px * sn, height + dz, half_l, 0.5 * width, 0.5 * thickness, yaw, pitch};
  Collision(out, slab);
  look.Twin(slab, LookTint::kTreadA);
  look.Edge(slab, thickness);  // the slab's -x face is the riser (its buried part is hidden)
}

void StepGeoms(std::ostringstream& out, TerrainLook& look, const StepParams& s, double yaw, double incline) {
  if (s.direction == Direction::kUp) {
    UpStepGeoms(out, look, s.height, s.distance, s.width, s.length, yaw, incline);
    return;
  }
  // down: the same block turned round about the edge line (yaw + pi, distance -> -distance
  // describe the same line), so it lies on the origin's side and its top rises towards
  // the origin for incline > 0
  UpStepGeoms(out, look, s.height, -s.distance, s.width, s.length, yaw + kPi, incline);
}

void RubbleGeoms(std::ostringstream& out, TerrainLook& look, const RubbleParams& r, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(r.x_min, r.x_max), uy(r.y_min, r.y_max), us(r.size_min, r.size_max),
      uh(r.height_min, r.height_max), uyaw(-kPi, kPi);
  for (int i = 0; i < r.count; ++i) {
    const double x = ux(rng), y = uy(rng), sx = us(rng), sy = us(rng), h = uh(rng), yaw = uyaw(rng);
    const TerrainBox block{"rubble_" + std::to_string(i), x, y, 0.5 * h, 0.5 * sx, 0.5 * sy, 0.5 * h, yaw};
    Collision(out, block);
    look.RubbleTwin(block, i);
  }
}

// One stair block: `edge_yaw` 0 has the edge at its -x face (up), pi at its +x face
// (down); the riser shows one rise above the tread below.
void Stair(std::ostringstream& out, TerrainLook& look, const TerrainBox& block, LookTint tint, double edge_yaw,
           double rise) {
  Collision(out, block);
  look.Twin(block, tint);
  TerrainBox edge = block;
  edge.yaw = edge_yaw;
  look.Edge(edge, rise);
}

LookTint TreadTint(int i) { return i % 2 == 0 ? LookTint::kTreadA : LookTint::kTreadB; }

void StairsGeoms(std::ostringstream& out, TerrainLook& look, const StairsParams& s) {
  // each tread is a full-height block from the ground, so there are no gaps under it
  if (s.direction == Direction::kUp) {
    for (int i = 0; i < s.count; ++i) {
      const double top = (i + 1) * s.rise;
      const bool last = (i + 1 == s.count);
      const double length = last ? s.landing : s.run;
      const double x0 = s.distance + i * s.run;
      Stair(out, look,
            {"stair_" + std::to_string(i), x0 + 0.5 * length, 0.0, 0.5 * top, 0.5 * length, 0.5 * s.width, 0.5 * top},
            TreadTint(i), 0.0, s.rise);
    }
    return;
  }
  // down: the landing ends at the first edge, then the treads, each one rise lower
  if (s.landing > 0.0) {
    const double top = s.count * s.rise;
    Stair(out, look,
          {"stair_landing", s.distance - 0.5 * s.landing, 0.0, 0.5 * top, 0.5 * s.landing, 0.5 * s.width, 0.5 * top},
          TreadTint(0), kPi, s.rise);
  }
  for (int i = 1; i < s.count; ++i) {
    const double top = (s.count - i) * s.rise;
    const double x0 = s.distance + (i - 1) * s.run;
    Stair(out, look,
          {"stair_" + std::to_string(i - 1), x0 + 0.5 * s.run, 0.0, 0.5 * top, 0.5 * s.run, 0.5 * s.width, 0.5 * top},
          TreadTint(i), kPi, s.rise);
  }
}

}  // namespace

std::string GenerateSceneXml(const SceneParams& p, const std::string& robot_include, VideoLook video_look) {
  const bool with_look = video_look == VideoLook::kOn;
  std::ostringstream out;
  out << "<!-- generated by stride terrain_scenes: type " << ToString(p.type) << ", seed " << p.seed
      << "; do not edit -->\n";
  out << "<mujoco model=\"stride_" << ToString(p.type) << "\">\n";
  out << "  <include file=\"" << robot_include << "\"/>\n";
  out << "  <statistic extent=\"" << MjcfNumber(kStatisticExtent) << "\" center=\"0 0 0.5\"/>\n";
  out << "  <visual>\n"
      << "    <global offwidth=\"" << p.offscreen_width << "\" offheight=\"" << p.offscreen_height << "\"/>\n"
      << "    <quality shadowsize=\"2048\" offsamples=\"0\"/>\n"
      << "    <map znear=\"" << MjcfNumber(kMapZnear) << "\" zfar=\"" << MjcfNumber(kMapZfar) << "\"/>\n"
      << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\"/>\n"
      << "  </visual>\n";
  out << "  <asset>\n"
      << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.6 0.75 0.9\" "
         "rgb2=\"0.95 0.95 1\" width=\"64\" height=\"64\"/>\n"
      << "    <texture name=\"terrain\" type=\"2d\" file=\"" << kTextureFile << "\"/>\n"
      << "    <material name=\"terrain\" texture=\"terrain\" texuniform=\"true\" "
         "texrepeat=\"1 1\" reflectance=\"0\"/>\n"
      << (with_look ? TerrainLook::Assets() : "") << "  </asset>\n";
  out << "  <default>\n"
      << "    <default class=\"terrain\">\n"
      << "      <geom group=\"0\" contype=\"0\" conaffinity=\"1\" condim=\"3\" friction=\"0.8 0.02 0.01\" "
         "material=\"terrain\"/>\n"
      << "    </default>\n"
      << (with_look ? TerrainLook::DefaultClass() : "") << "  </default>\n";
  out << "  <worldbody>\n"
      << "    <light name=\"sun\" pos=\"2 -2 6\" dir=\"-0.3 0.3 -1\" directional=\"true\" "
         "castshadow=\"true\" diffuse=\"0.6 0.6 0.6\"/>\n"
      << "    <geom name=\"ground\" class=\"terrain\" type=\"plane\" size=\"25 25 0.1\"/>\n";
  TerrainLook look;
  switch (p.type) {
    case TerrainType::kFlat: break;
    case TerrainType::kStep: StepGeoms(out, look, p.step, 0.0, 0.0); break;
    case TerrainType::kSlantedStep:
      StepGeoms(out, look, p.slanted_step.step, p.slanted_step.angle_deg * kPi / 180.0,
                p.slanted_step.incline_deg * kPi / 180.0);
      break;
    case TerrainType::kRubble: RubbleGeoms(out, look, p.rubble, p.seed); break;
    case TerrainType::kStairs: StairsGeoms(out, look, p.stairs); break;
  }
  // after every colliding geom, so their ids are those of the scene without the look
  if (with_look) out << look.Geoms();
  out << "  </worldbody>\n</mujoco>\n";
  return out.str();
}

std::string WriteScene(const SceneParams& params, const std::string& dir, const std::string& robot_model_path,
                       VideoLook video_look) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path robot = fs::weakly_canonical(fs::absolute(robot_model_path));
  const fs::path base = fs::weakly_canonical(fs::absolute(dir));
  const std::string include = fs::relative(robot, base).generic_string();
  const fs::path scene = base / "scene.xml";
  const fs::path texture = base / kTextureFile;
  // fast PNG compression: the file is a per-run artefact, size matters less than time
  if (!cv::imwrite(texture.string(), MakeTerrainTexture(params.seed), {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error(texture.string() + ": cannot write terrain texture");
  }
  std::ofstream out(scene);
  out << GenerateSceneXml(params, include, video_look);
  out.close();
  if (!out) throw std::runtime_error(scene.string() + ": cannot write scene");
  return scene.string();
}

}  // namespace stride::scenes
