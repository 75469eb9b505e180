#include "tools/runner/batch_file.h"

#include <filesystem>

#include "config/strict_yaml.h"

namespace stride::runner {

BatchFile LoadBatchFile(const std::string& path) {
  const YAML::Node root_node = config::LoadYamlFile(path);
  const config::StrictMap root(root_node, path, "");
  BatchFile b;
  b.file = path;
  b.description = root.Optional<std::string>("description", "");
  const YAML::Node runs = root.Sequence("runs");
  if (runs.size() == 0) root.Fail("runs", "'runs' must list at least one run");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  for (size_t i = 0; i < runs.size(); ++i) {
    const config::StrictMap entry = config::SequenceEntry(runs, i, path, "runs");
    BatchFileRun run;
    const std::string scenario = entry.Required<std::string>("scenario");
    if (scenario.empty()) entry.Fail("scenario", "'" + entry.KeyPath("scenario") + "' is empty");
    run.scenario = std::filesystem::path(scenario).is_absolute() ? scenario : (folder / scenario).string();
    run.blind = entry.Optional<bool>("blind", false);
    entry.Finish();
    b.runs.push_back(run);
  }
  root.Finish();
  return b;
}

}  // namespace stride::runner
