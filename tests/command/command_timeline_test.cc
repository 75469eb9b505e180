// The command timeline: its strict reader and the file the runner hands the controller.
#include "command/command_timeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace stride::command {
namespace {

CommandTimeline Parse(const std::string& yaml) {
  const config::StrictMap root(config::LoadYamlString(yaml, "timeline.yaml"), "timeline.yaml", "");
  CommandTimeline timeline = ReadCommandTimeline(root);
  root.Finish();
  return timeline;
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Parse(yaml);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CommandTimeline, ReadsEntriesWithDefaults) {
  const auto t = Parse(
      "commands:\n"
      "  - {t: 0.0, behavior: stand}\n"
      "  - {t: 4.0, behavior: walk, gait: static_walk, velocity: [0.1, -0.05, 0.2]}\n");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].behavior, Behavior::kStand);
  EXPECT_EQ(t[0].gait, "trot");
  EXPECT_EQ(t[0].velocity, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(t[1].t, 4.0);
  EXPECT_EQ(t[1].behavior, Behavior::kWalk);
  EXPECT_EQ(t[1].gait, "static_walk");
  EXPECT_EQ(t[1].velocity, (std::array<double, 3>{0.1, -0.05, 0.2}));
}

TEST(CommandTimeline, AbsentKeyGivesEmptyTimeline) {
  const config::StrictMap root(config::LoadYamlString("{}", "t.yaml"), "t.yaml", "");
  EXPECT_TRUE(ReadCommandTimeline(root).empty());
}

TEST(CommandTimeline, ErrorsNameLineAndKey) {
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: run}\n").find("timeline.yaml:2"), std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: run}\n").find("must be stand or walk"), std::string::npos);
  EXPECT_NE(
      ErrorOf("commands:\n  - {t: 1, behavior: stand}\n  - {t: 0.5, behavior: stand}\n").find("goes back in time"),
      std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: .nan, behavior: stand}\n").find("commands[0].t"), std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: -1, behavior: stand}\n").find("commands[0].t"), std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: walk, velocity: [.inf, 0, 0]}\n").find("velocity"),
            std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: walk, velocity: [0, 0]}\n").find("velocity"), std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: walk, gait: \"a b\"}\n").find("gait"), std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {t: 0, behavior: walk, speed: 1}\n").find("unknown key 'speed'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("commands:\n  - {behavior: walk}\n").find("missing required key"), std::string::npos);
}

TEST(CommandTimeline, FileRoundTripIsExact) {
  const CommandTimeline timeline = {{0.0, Behavior::kStand, "trot", {0, 0, 0}},
                                    {4.0 + 1e-12, Behavior::kWalk, "flying_trot", {0.1, -0.3, 1.0 / 3.0}},
                                    {22.5, Behavior::kStand, "trot", {0, 0, 0}}};
  const auto path = std::filesystem::temp_directory_path() / "stride_timeline_roundtrip.yaml";
  std::ofstream(path) << FormatCommandTimelineFile(timeline);
  EXPECT_EQ(LoadCommandTimelineFile(path.string()), timeline);
  std::ofstream(path) << FormatCommandTimelineFile({});
  EXPECT_TRUE(LoadCommandTimelineFile(path.string()).empty());
  std::filesystem::remove(path);
}

TEST(CommandTimeline, FileWithOtherKeysIsRejected) {
  const auto path = std::filesystem::temp_directory_path() / "stride_timeline_extra.yaml";
  std::ofstream(path) << "commands: []\nscene: {type: flat}\n";
  try {
    LoadCommandTimelineFile(path.string());
    ADD_FAILURE() << "a timeline file with a scene key was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'scene'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace stride::command
