// A static terrain box as the scene generator writes it into MJCF: centre, half sizes
// and the rotation R = Rz(yaw) Ry(pitch) (metres, radians, world frame). The same
// attribute text is used for the box that collides and for its video look
// (terrain_look.h), so both are the same box to the last digit.
#pragma once

#include <array>
#include <string>

namespace stride::scenes {

struct TerrainBox {
  std::string name;
  double x = 0, y = 0, z = 0;     // m, centre (world)
  double hx = 0, hy = 0, hz = 0;  // m, half sizes along the box axes
  double yaw = 0, pitch = 0;      // rad, R = Rz(yaw) Ry(pitch)

  // p_world = centre + R p_box
  std::array<double, 3> ToWorld(double bx, double by, double bz) const;
};

// A number as the scene files write it: fixed "%.6f", independent of locale.
std::string MjcfNumber(double v);

// ` type="box" pos="..." size="..."` and ` quat="..."` unless yaw = pitch = 0.
std::string BoxAttributes(const TerrainBox& box);

}  // namespace stride::scenes
