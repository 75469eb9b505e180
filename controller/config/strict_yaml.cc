#include "config/strict_yaml.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace stride::config {

YAML::Node LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return LoadYamlString(text.str(), path);
}

YAML::Node LoadYamlString(const std::string& text, const std::string& source_name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) throw ConfigError(source_name + ": empty document");
    return root;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string Where(const std::string& file, const YAML::Node& node) {
  if (!node) return file;
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

StrictMap::StrictMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) {
    throw ConfigError(Where(file_, node_) + ": '" + (path_.empty() ? "<root>" : path_) +
                      "' must be a mapping of keys to values");
  }
}

bool StrictMap::Has(const std::string& key) const { return static_cast<bool>(node_[key]); }

std::string StrictMap::KeyPath(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

std::string StrictMap::UnreadKeysHint() const {
  std::string unread;
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (!read_.count(key)) unread += (unread.empty() ? "" : ", ") + key;
  }
  return unread.empty() ? "" : " (unrecognised keys here: " + unread + ")";
}

YAML::Node StrictMap::Find(const std::string& key) const {
  read_.insert(key);
  return node_[key];
}

std::vector<double> StrictMap::RequiredVector(const std::string& key, size_t size) const {
  const YAML::Node value = Find(key);
  if (!value) Fail("", "missing required key '" + KeyPath(key) + "'" + UnreadKeysHint());
  if (!value.IsSequence() || value.size() != size) {
    throw ConfigError(Where(file_, value) + ": key '" + KeyPath(key) + "' must be a list of " +
                      std::to_string(size) + " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < size; ++i) {
    try {
      out.push_back(value[i].as<double>());
    } catch (const YAML::Exception&) {
      throw ConfigError(Where(file_, value[i]) + ": entry " + std::to_string(i) + " of '" +
                        KeyPath(key) + "' is not a number");
    }
  }
  return out;
}

StrictMap StrictMap::Map(const std::string& key) const {
  const YAML::Node value = Find(key);
  if (!value) Fail("", "missing required section '" + KeyPath(key) + "'" + UnreadKeysHint());
  return StrictMap(value, file_, KeyPath(key));
}

YAML::Node StrictMap::Sequence(const std::string& key) const {
  const YAML::Node value = Find(key);
  if (!value) Fail("", "missing required list '" + KeyPath(key) + "'" + UnreadKeysHint());
  if (!value.IsSequence()) {
    throw ConfigError(Where(file_, value) + ": '" + KeyPath(key) + "' must be a list");
  }
  return value;
}

YAML::Node StrictMap::Raw(const std::string& key) const { return Find(key); }

void StrictMap::Finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (read_.count(key)) continue;
    std::string known;
    for (const auto& k : read_) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(Where(file_, entry.first) + ": unknown key '" + key + "' in '" +
                      (path_.empty() ? "<root>" : path_) + "' (known: " + known + ")");
  }
}

void StrictMap::Fail(const std::string& key, const std::string& message) const {
  const YAML::Node at = key.empty() ? node_ : node_[key];
  throw ConfigError(Where(file_, at ? at : node_) + ": " + message);
}

StrictMap SequenceEntry(const YAML::Node& sequence, size_t index, const std::string& file,
                        const std::string& parent_path) {
  return StrictMap(sequence[index], file, parent_path + "[" + std::to_string(index) + "]");
}

}  // namespace stride::config
