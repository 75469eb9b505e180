#include "terrain_scenes/terrain_box.h"

#include <cmath>
#include <cstdio>

namespace stride::scenes {

std::array<double, 3> TerrainBox::ToWorld(double bx, double by, double bz) const {
  // Ry(pitch) then Rz(yaw)
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double rx = cp * bx + sp * bz, rz = -sp * bx + cp * bz;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  return {x + cy * rx - sy * by, y + sy * rx + cy * by, z + rz};
}

std::string MjcfNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

std::string BoxAttributes(const TerrainBox& b) {
  auto v3 = [](double a, double c, double d) { return MjcfNumber(a) + " " + MjcfNumber(c) + " " + MjcfNumber(d); };
  std::string out = " type=\"box\" pos=\"" + v3(b.x, b.y, b.z) + "\" size=\"" + v3(b.hx, b.hy, b.hz) + "\"";
  if (b.yaw != 0.0 || b.pitch != 0.0) {
    // R = Rz(yaw) Ry(pitch): quaternion product qz * qy
    const double cz = std::cos(0.5 * b.yaw), sz = std::sin(0.5 * b.yaw);
    const double cy = std::cos(0.5 * b.pitch), sy = std::sin(0.5 * b.pitch);
    out += " quat=\"" + MjcfNumber(cz * cy) + " " + MjcfNumber(-sz * sy) + " " + MjcfNumber(cz * sy) + " " +
           MjcfNumber(sz * cy) + "\"";
  }
  return out;
}

}  // namespace stride::scenes
