// stride sweep: the sweep file is read strictly, variants are the cartesian product,
// and a variant's source root is what the controller's own loaders read.
#include "tools/runner/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/controller_config.h"
#include "config/strict_yaml.h"
#include "motion/motion_config.h"
#include "motion/torso_control.h"
#include "test_support/test_paths.h"

namespace stride::runner {
namespace {

namespace fs = std::filesystem;

std::string WriteSweep(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/my_sweep.yaml";
  std::ofstream(path) << text;
  return path;
}

const char* kTwoParameters =
    "description: lambda and the kinematic slack weight\n"
    "scenario: scenarios/trot_forward.yaml\n"
    "parameters:\n"
    "  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}\n"
    "  - file: config/motion/motion_optimizer.yaml\n"
    "    key: slacks.soft_penalty.lambda_quad\n"
    "    values: [1.0e3, 1.0e5]\n";

// LoadSweep's message for `text`, or "" if it loads
std::string ErrorOf(const std::string& text) {
  const std::string path = WriteSweep(testing::ScratchDir(), text);
  try {
    LoadSweep(path, STRIDE_SOURCE_DIR);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Sweep, LoadsAndExpandsTheCartesianProductFirstParameterSlowest) {
  const Sweep sweep = LoadSweep(WriteSweep(testing::ScratchDir(), kTwoParameters), STRIDE_SOURCE_DIR);
  EXPECT_EQ(sweep.name, "my_sweep");
  EXPECT_EQ(sweep.scenario, "scenarios/trot_forward.yaml");
  ASSERT_EQ(sweep.parameters.size(), 2u);
  const auto variants = ExpandSweep(sweep);
  ASSERT_EQ(variants.size(), 6u);
  const std::vector<std::pair<double, double>> expected = {{0.0, 1e3},  {0.0, 1e5}, {0.25, 1e3},
                                                           {0.25, 1e5}, {0.5, 1e3}, {0.5, 1e5}};
  for (size_t v = 0; v < variants.size(); ++v) {
    EXPECT_EQ(variants[v].id, "v0" + std::to_string(v));
    EXPECT_DOUBLE_EQ(variants[v].values[0].as<double>(), expected[v].first);
    EXPECT_DOUBLE_EQ(variants[v].values[1].as<double>(), expected[v].second);
    ASSERT_EQ(variants[v].labels.size(), 2u);
    EXPECT_EQ(variants[v].labels[0].first, "pitch_scale");
    EXPECT_EQ(variants[v].labels[1].first, "slacks.soft_penalty.lambda_quad");
  }
  EXPECT_EQ(variants[3].labels[0].second, "0.25");
}

TEST(Sweep, VariantRootIsReadByTheControllersOwnLoaders) {
  const std::string dir = testing::ScratchDir();
  const Sweep sweep = LoadSweep(WriteSweep(dir, kTwoParameters), STRIDE_SOURCE_DIR);
  const auto variants = ExpandSweep(sweep);
  const std::string root = WriteVariantRoot(sweep, variants[3], STRIDE_SOURCE_DIR, dir + "/variants");
  EXPECT_EQ(fs::path(root).filename(), "v03");
  // the swept values, through the loaders the controller uses
  const auto torso = motion::LoadTorsoControlConfig(root + "/config/motion/torso_control.yaml");
  EXPECT_DOUBLE_EQ(torso.pitch_scale, 0.25);
  const auto motion = motion::LoadMotionConfig(root + "/config/motion/motion_optimizer.yaml");
  EXPECT_DOUBLE_EQ(motion.soft_penalty.lambda_quad, 1e5);
  // everything else as shipped
  const auto shipped_torso = motion::LoadTorsoControlConfig(testing::SourcePath("config/motion/torso_control.yaml"));
  EXPECT_DOUBLE_EQ(torso.time_constant, shipped_torso.time_constant);
  EXPECT_DOUBLE_EQ(torso.nominal_height, shipped_torso.nominal_height);
  const auto shipped_motion = motion::LoadMotionConfig(testing::SourcePath("config/motion/motion_optimizer.yaml"));
  EXPECT_DOUBLE_EQ(motion.soft_penalty.lambda_lin, shipped_motion.soft_penalty.lambda_lin);
  EXPECT_EQ(motion.sqp.max_iterations, shipped_motion.sqp.max_iterations);
  // files that are not swept are byte-identical copies; models/ is the source's
  EXPECT_EQ(testing::ReadFile(root + "/config/wbc/wbc.yaml"),
            testing::ReadFile(testing::SourcePath("config/wbc/wbc.yaml")));
  EXPECT_NO_THROW(app::LoadControllerConfig(root + "/config/controller/default.yaml"));
  EXPECT_TRUE(fs::is_symlink(root + "/models"));
  EXPECT_EQ(fs::canonical(root + "/models"), fs::canonical(testing::SourcePath("models")));
}

TEST(Sweep, ListValuesReplaceListsOfTheSameLength) {
  const std::string dir = testing::ScratchDir();
  const Sweep sweep = LoadSweep(WriteSweep(dir,
                                           "scenario: scenarios/stand.yaml\n"
                                           "parameters:\n"
                                           "  - file: config/controller/default.yaml\n"
                                           "    key: stand.kp\n"
                                           "    values: [[100, 120, 140]]\n"),
                                STRIDE_SOURCE_DIR);
  const auto variants = ExpandSweep(sweep);
  ASSERT_EQ(variants.size(), 1u);
  EXPECT_EQ(variants[0].labels[0].second, "[100, 120, 140]");
  const std::string root = WriteVariantRoot(sweep, variants[0], STRIDE_SOURCE_DIR, dir + "/variants");
  const auto c = app::LoadControllerConfig(root + "/config/controller/default.yaml");
  EXPECT_DOUBLE_EQ(c.stand.kp[0], 100.0);
  EXPECT_DOUBLE_EQ(c.stand.kp[2], 140.0);
}

TEST(Sweep, BadSweepFilesNameWhatIsWrongAndWhere) {
  const std::string head = "scenario: scenarios/stand.yaml\nparameters:\n";
  // unknown key in the sweep file, with its line
  std::string e = ErrorOf(head + "  - {file: config/motion/torso_control.yaml, key: pitch_scale, valeus: [0.1]}\n");
  EXPECT_NE(e.find("my_sweep.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("valeus"), std::string::npos) << e;
  // a key that is not in the config file: names the missing part and the keys there
  e = ErrorOf(head +
              "  - {file: config/motion/motion_optimizer.yaml, key: slacks.soft_penalty.lambda_cubic, values: [1]}\n");
  EXPECT_NE(e.find("no key 'lambda_cubic'"), std::string::npos) << e;
  EXPECT_NE(e.find("lambda_lin, lambda_quad"), std::string::npos) << e;
  // a file that does not exist / is outside config/
  e = ErrorOf(head + "  - {file: config/motion/nope.yaml, key: a, values: [1]}\n");
  EXPECT_NE(e.find("no config file"), std::string::npos) << e;
  e = ErrorOf(head + "  - {file: models/anymal/anymal.xml, key: a, values: [1]}\n");
  EXPECT_NE(e.find("must be a path under config/"), std::string::npos) << e;
  e = ErrorOf(head + "  - {file: config/../CMakeLists.txt, key: a, values: [1]}\n");
  EXPECT_NE(e.find("must be a path under config/"), std::string::npos) << e;
  // value shapes: a list for a scalar, a list of the wrong length, a map
  e = ErrorOf(head + "  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [[0.1, 0.2]]}\n");
  EXPECT_NE(e.find("my_sweep.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a single value"), std::string::npos) << e;
  e = ErrorOf(head + "  - {file: config/controller/default.yaml, key: stand.kp, values: [[1, 2]]}\n");
  EXPECT_NE(e.find("must be a list of 3 values"), std::string::npos) << e;
  e = ErrorOf(head + "  - {file: config/controller/default.yaml, key: stand, values: [1]}\n");
  EXPECT_NE(e.find("not maps"), std::string::npos) << e;
  // no values, no parameters, the same key twice, a missing scenario
  e = ErrorOf(head + "  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: []}\n");
  EXPECT_NE(e.find("at least one value"), std::string::npos) << e;
  e = ErrorOf("scenario: scenarios/stand.yaml\nparameters: []\n");
  EXPECT_NE(e.find("at least one parameter"), std::string::npos) << e;
  e = ErrorOf(head + "  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.1]}\n" +
              "  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.2]}\n");
  EXPECT_NE(e.find("swept twice"), std::string::npos) << e;
  e = ErrorOf(
      "scenario: scenarios/nope.yaml\nparameters:\n  - {file: config/motion/torso_control.yaml, key: pitch_scale, "
      "values: [0.1]}\n");
  EXPECT_NE(e.find("no scenario file"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(kTwoParameters + std::string("extra: 1\n")).find("unknown key 'extra'"), std::string::npos);
}

TEST(Sweep, ShippedSweepsLoad) {
  for (const auto& entry : fs::directory_iterator(testing::SourcePath("sweeps"))) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Sweep sweep = LoadSweep(entry.path().string(), STRIDE_SOURCE_DIR);
    EXPECT_FALSE(sweep.description.empty());
    EXPECT_GE(ExpandSweep(sweep).size(), 2u);
  }
}

}  // namespace
}  // namespace stride::runner
