#include "terrain_scenes/scene_params.h"

namespace stride::scenes {
namespace {

StepParams ReadStep(const config::StrictMap& m) {
  StepParams p;
  p.height = m.Required<double>("height");
  p.distance = m.Required<double>("distance");
  p.width = m.Required<double>("width");
  p.length = m.Optional<double>("length", p.length);
  if (p.height <= 0 || p.width <= 0 || p.length <= 0) {
    m.Fail("", "'" + m.path() + "': height, width and length must be positive");
  }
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

SceneParams ReadSceneParams(const config::StrictMap& map, std::uint32_t seed) {
  SceneParams p;
  p.seed = seed;
  const std::string type = map.Required<std::string>("type");
  p.offscreen_width = map.Optional<int>("offscreen_width", p.offscreen_width);
  p.offscreen_height = map.Optional<int>("offscreen_height", p.offscreen_height);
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
    p.slanted_step.angle_deg = m.Required<double>("angle_deg");
    p.slanted_step.incline_deg = m.Optional<double>("incline_deg", 0.0);
    if (std::abs(p.slanted_step.angle_deg) >= 80.0 || std::abs(p.slanted_step.incline_deg) >= 45.0) {
      m.Fail("", "'" + m.path() + "': angle_deg must be within +-80 and incline_deg within +-45");
    }
    m.Finish();
  } else if (type == "rubble") {
    p.type = TerrainType::kRubble;
    const auto m = map.Map("rubble");
    auto& r = p.rubble;
    r.count = m.Required<int>("count");
    const auto region = m.RequiredVector("region", 4);
    r.x_min = region[0]; r.x_max = region[1]; r.y_min = region[2]; r.y_max = region[3];
    const auto size = m.RequiredVector("size_range", 2);
    r.size_min = size[0]; r.size_max = size[1];
    const auto height = m.RequiredVector("height_range", 2);
    r.height_min = height[0]; r.height_max = height[1];
    if (r.count < 0 || r.count > 2000) m.Fail("count", "'rubble.count' must be in [0, 2000]");
    CheckRange(m, r.x_min, r.x_max, "region x");
    CheckRange(m, r.y_min, r.y_max, "region y");
    CheckRange(m, r.size_min, r.size_max, "size_range");
    CheckRange(m, r.height_min, r.height_max, "height_range");
    if (r.size_min <= 0 || r.height_min <= 0) m.Fail("", "'rubble': sizes and heights must be positive");
    m.Finish();
  } else if (type == "stairs") {
    p.type = TerrainType::kStairs;
    const auto m = map.Map("stairs");
    auto& s = p.stairs;
    s.count = m.Required<int>("count");
    s.rise = m.Required<double>("rise");
    s.run = m.Required<double>("run");
    s.width = m.Required<double>("width");
    s.distance = m.Required<double>("distance");
    s.landing = m.Optional<double>("landing", s.landing);
    if (s.count < 1 || s.count > 50 || s.rise <= 0 || s.run <= 0 || s.width <= 0) {
      m.Fail("", "'stairs': count must be in [1, 50] and rise, run, width positive");
    }
    m.Finish();
  } else {
    map.Fail("type", "unknown scene type '" + type +
                         "' (known: flat, step, slanted_step, rubble, stairs)");
  }
  map.Finish();
  return p;
}

}  // namespace stride::scenes
