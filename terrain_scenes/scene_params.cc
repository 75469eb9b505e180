#include "terrain_scenes/scene_params.h"

namespace stride::scenes {
namespace {

Direction ReadDirection(const config::StrictMap& m) {
  const std::string direction = m.Optional<std::string>("direction", "up");
  if (direction == "up") return Direction::kUp;
  if (direction == "down") return Direction::kDown;
  m.Fail("direction", "'" + m.KeyPath("direction") + "' must be up or down, not '" + direction + "'");
}

StepParams ReadStep(const config::StrictMap& m) {
  StepParams p;
  p.direction = ReadDirection(m);
  p.height = m.RequiredNumber("height", config::OpenClosed(0, 2));
  p.distance = m.RequiredNumber("distance", config::Closed(-50, 50));
  p.width = m.RequiredNumber("width", config::OpenClosed(0, 100));
  p.length = m.OptionalNumber("length", p.length, config::OpenClosed(0, 100));
  return p;
}

void CheckRange(const config::StrictMap& m, double lo, double hi, const std::string& what) {
  if (!(lo <= hi)) m.Fail("", "'" + m.path() + "': " + what + " minimum exceeds maximum");
}

}  // namespace

const char* ToString(TerrainType type) {
  switch (type) {
    case TerrainType::kFlat: return "flat";
    case TerrainType::kStep: return "step";
    case TerrainType::kSlantedStep: return "slanted_step";
    case TerrainType::kRubble: return "rubble";
    case TerrainType::kStairs: return "stairs";
  }
  return "unknown";
}

const char* ToString(Direction direction) { return direction == Direction::kUp ? "up" : "down"; }

std::string TerrainKind(const SceneParams& p) {
  switch (p.type) {
    case TerrainType::kFlat: return "flat";
    case TerrainType::kStep: return std::string("step_") + ToString(p.step.direction);
    case TerrainType::kSlantedStep: return std::string("slanted_step_") + ToString(p.slanted_step.step.direction);
    case TerrainType::kRubble: return "rubble";
    case TerrainType::kStairs: return std::string("stairs_") + ToString(p.stairs.direction);
  }
  return "unknown";
}

SceneParams ReadSceneParams(const config::StrictMap& map, std::uint32_t seed) {
  SceneParams p;
  p.seed = seed;
  const std::string type = map.Required<std::string>("type");
  p.offscreen_width = map.OptionalInt("offscreen_width", p.offscreen_width, 16, 4096);
  p.offscreen_height = map.OptionalInt("offscreen_height", p.offscreen_height, 16, 4096);
  if (type == "flat") {
    p.type = TerrainType::kFlat;
  } else if (type == "step") {
    p.type = TerrainType::kStep;
    const auto m = map.Map("step");
    p.step = ReadStep(m);
    m.Finish();
  } else if (type == "slanted_step") {
    p.type = TerrainType::kSlantedStep;
    const auto m = map.Map("slanted_step");
    p.slanted_step.step = ReadStep(m);
    p.slanted_step.angle_deg = m.RequiredNumber("angle_deg", config::Open(-80, 80));
    p.slanted_step.incline_deg = m.OptionalNumber("incline_deg", 0.0, config::Open(-45, 45));
    m.Finish();
  } else if (type == "rubble") {
    p.type = TerrainType::kRubble;
    const auto m = map.Map("rubble");
    auto& r = p.rubble;
    r.count = m.RequiredInt("count", 0, 2000);
    const auto region = m.RequiredVector("region", 4, config::Closed(-50, 50));
    r.x_min = region[0];
    r.x_max = region[1];
    r.y_min = region[2];
    r.y_max = region[3];
    const auto size = m.RequiredVector("size_range", 2, config::OpenClosed(0, 10));
    r.size_min = size[0];
    r.size_max = size[1];
    const auto height = m.RequiredVector("height_range", 2, config::OpenClosed(0, 2));
    r.height_min = height[0];
    r.height_max = height[1];
    CheckRange(m, r.x_min, r.x_max, "region x");
    CheckRange(m, r.y_min, r.y_max, "region y");
    CheckRange(m, r.size_min, r.size_max, "size_range");
    CheckRange(m, r.height_min, r.height_max, "height_range");
    m.Finish();
  } else if (type == "stairs") {
    p.type = TerrainType::kStairs;
    const auto m = map.Map("stairs");
    auto& s = p.stairs;
    s.count = m.RequiredInt("count", 1, 50);
    s.rise = m.RequiredNumber("rise", config::OpenClosed(0, 1));
    s.run = m.RequiredNumber("run", config::OpenClosed(0, 5));
    s.width = m.RequiredNumber("width", config::OpenClosed(0, 100));
    s.distance = m.RequiredNumber("distance", config::Closed(-50, 50));
    s.landing = m.OptionalNumber("landing", s.landing, config::Closed(0, 100));
    s.direction = ReadDirection(m);
    m.Finish();
  } else {
    map.Fail("type", "unknown scene type '" + type + "' (known: flat, step, slanted_step, rubble, stairs)");
  }
  map.Finish();
  return p;
}

}  // namespace stride::scenes
