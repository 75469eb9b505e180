#include "tools/runner/sweep.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/json_file.h"
#include "config/strict_yaml.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  return parts;
}

// The node at a dotted key path, or an undefined node; then `missing` gets the first
// part that is not there and `parent` the node that lacks it.
YAML::Node FindKey(const YAML::Node& root, const std::vector<std::string>& parts, std::string* missing,
                   YAML::Node* parent) {
  YAML::Node node;
  node.reset(root);
  for (const auto& part : parts) {
    if (!node.IsMap() || !node[part]) {
      *missing = part;
      parent->reset(node);
      return YAML::Node(YAML::NodeType::Undefined);
    }
    node.reset(node[part]);
  }
  return node;
}

std::string KeysOf(const YAML::Node& map) {
  std::string keys;
  if (!map.IsMap()) return keys;
  for (const auto& entry : map) keys += (keys.empty() ? "" : ", ") + entry.first.as<std::string>();
  return keys;
}

// The shipped value must be a scalar or a list of scalars; the sweep value the same shape.
// where the shipped value is a number, the swept one must be a finite number
void CheckNumber(const YAML::Node& shipped, const YAML::Node& value, const std::string& where,
                 const std::string& what) {
  double number = 0.0;
  if (!YAML::convert<double>::decode(shipped, number)) return;
  if (!YAML::convert<double>::decode(value, number) || !std::isfinite(number)) {
    throw config::ConfigError(where + ": " + what + " = '" + value.Scalar() +
                              "' must be a finite number (the shipped value is one)");
  }
}

void CheckShape(const YAML::Node& shipped, const YAML::Node& value, const std::string& where, const std::string& what) {
  if (shipped.IsScalar()) {
    if (!value.IsScalar())
      throw config::ConfigError(where + ": " + what + " must be a single value (the shipped value is one)");
    CheckNumber(shipped, value, where, what);
    return;
  }
  if (shipped.IsSequence()) {
    if (!value.IsSequence() || value.size() != shipped.size()) {
      throw config::ConfigError(where + ": " + what + " must be a list of " + std::to_string(shipped.size()) +
                                " values (like the shipped value)");
    }
    for (size_t i = 0; i < value.size(); ++i) {
      if (!value[i].IsScalar()) throw config::ConfigError(where + ": " + what + " must hold plain values");
      CheckNumber(shipped[i], value[i], where, what + " entry " + std::to_string(i));
    }
    return;
  }
  throw config::ConfigError(where + ": " + what + ": only single values and lists can be swept, not maps");
}

}  // namespace

std::string YamlText(const YAML::Node& value) {
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

Sweep LoadSweep(const std::string& path, const std::string& source_dir) {
  const YAML::Node root = config::LoadYamlFile(path);
  const config::StrictMap map(root, path, "");
  Sweep sweep;
  sweep.file = path;
  sweep.name = fs::path(path).stem().string();
  sweep.description = map.Optional<std::string>("description", "");
  sweep.scenario = map.Required<std::string>("scenario");
  const fs::path scenario_path =
      fs::path(sweep.scenario).is_absolute() ? fs::path(sweep.scenario) : fs::path(source_dir) / sweep.scenario;
  if (!fs::exists(scenario_path)) map.Fail("scenario", "no scenario file '" + scenario_path.string() + "'");
  const YAML::Node parameters = map.Sequence("parameters");
  if (parameters.size() == 0) map.Fail("parameters", "needs at least one parameter");
  for (size_t i = 0; i < parameters.size(); ++i) {
    const config::StrictMap entry = config::SequenceEntry(parameters, i, path, "parameters");
    SweepParameter p;
    p.file = entry.Required<std::string>("file");
    p.key = entry.Required<std::string>("key");
    const fs::path file(p.file);
    if (file.is_absolute() || file.lexically_normal().begin()->string() != "config" ||
        file.lexically_normal().string().find("..") != std::string::npos) {
      entry.Fail("file", "'" + p.file + "' must be a path under config/ of the source root");
    }
    const std::string config_path = (fs::path(source_dir) / file).string();
    if (!fs::exists(config_path)) entry.Fail("file", "no config file '" + config_path + "'");
    const YAML::Node config = config::LoadYamlFile(config_path);
    std::string missing;
    YAML::Node parent;
    const YAML::Node shipped = FindKey(config, SplitKey(p.key), &missing, &parent);
    if (!shipped.IsDefined()) {
      const std::string known = KeysOf(parent);
      entry.Fail("key", "'" + p.key + "' is not in " + p.file + ": no key '" + missing + "'" +
                            (known.empty() ? "" : " (keys there: " + known + ")"));
    }
    const YAML::Node values = entry.Sequence("values");
    if (values.size() == 0) entry.Fail("values", "needs at least one value");
    for (size_t k = 0; k < values.size(); ++k) {
      CheckShape(shipped, values[k], config::Where(path, values[k]),
                 "value " + std::to_string(k) + " of parameters[" + std::to_string(i) + "].values");
      p.values.push_back(YAML::Clone(values[k]));
    }
    entry.Finish();
    for (const auto& other : sweep.parameters) {
      if (other.file == p.file && other.key == p.key)
        entry.Fail("key", "'" + p.key + "' of " + p.file + " is swept twice");
    }
    sweep.parameters.push_back(std::move(p));
  }
  map.Finish();
  return sweep;
}

std::vector<SweepVariant> ExpandSweep(const Sweep& sweep) {
  size_t count = 1;
  for (const auto& p : sweep.parameters) count *= p.values.size();
  std::vector<SweepVariant> variants(count);
  for (size_t v = 0; v < count; ++v) {
    char id[16];
    std::snprintf(id, sizeof(id), count > 100 ? "v%03zu" : "v%02zu", v);
    variants[v].id = id;
    // mixed radix, the last parameter fastest
    size_t rest = v;
    std::vector<size_t> index(sweep.parameters.size());
    for (size_t i = sweep.parameters.size(); i-- > 0;) {
      index[i] = rest % sweep.parameters[i].values.size();
      rest /= sweep.parameters[i].values.size();
    }
    for (size_t i = 0; i < sweep.parameters.size(); ++i) {
      const YAML::Node& value = sweep.parameters[i].values[index[i]];
      variants[v].values.push_back(value);
      variants[v].labels.emplace_back(sweep.parameters[i].key, YamlText(value));
    }
  }
  return variants;
}

std::string WriteVariantRoot(const Sweep& sweep, const SweepVariant& variant, const std::string& source_dir,
                             const std::string& dir) {
  const fs::path root = fs::absolute(fs::path(dir) / variant.id);
  fs::remove_all(root);
  fs::create_directories(root);
  fs::create_symlink(fs::canonical(fs::path(source_dir) / "models"), root / "models");
  fs::copy(fs::path(source_dir) / "config", root / "config", fs::copy_options::recursive);
  for (size_t i = 0; i < sweep.parameters.size(); ++i) {
    const auto& p = sweep.parameters[i];
    const std::string path = (root / p.file).string();
    YAML::Node config = config::LoadYamlFile(path);  // earlier parameters of the same file stay
    const auto parts = SplitKey(p.key);
    YAML::Node parent;
    parent.reset(config);
    for (size_t k = 0; k + 1 < parts.size(); ++k) parent.reset(parent[parts[k]]);
    parent[parts.back()] = YAML::Clone(variant.values[i]);
    YAML::Emitter out;
    out << config;
    common::WriteFileAtomically(path, "# stride sweep " + sweep.name + ", variant " + variant.id + ": generated from " +
                                          p.file + " of the source tree\n" + out.c_str() + "\n");
  }
  return root.string();
}

}  // namespace stride::runner
