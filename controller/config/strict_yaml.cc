#include "config/strict_yaml.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>

namespace stride::config {
namespace {

std::string At(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

// yaml-cpp keeps every entry of a mapping but lookups find only one of a repeated key,
// and it accepts keys that are lists or maps: both are rejected here, for the whole tree
void CheckKeys(const YAML::Node& node, const std::string& file) {
  if (node.IsSequence()) {
    for (const YAML::Node& child : node) CheckKeys(child, file);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, YAML::Mark> seen;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) {
      throw ConfigError(At(file, entry.first.Mark()) + ": a key must be a plain name, not a " +
                        (entry.first.IsSequence() ? "list"
                         : entry.first.IsMap()    ? "mapping"
                                                  : "null"));
    }
    const std::string& key = entry.first.Scalar();
    const auto [it, inserted] = seen.emplace(key, entry.first.Mark());
    if (!inserted) {
      throw ConfigError(At(file, entry.first.Mark()) + ": duplicate key '" + key + "' (first given at line " +
                        std::to_string(it->second.line + 1) + ")");
    }
    CheckKeys(entry.second, file);
  }
}

// Where each document of a YAML stream starts; the content is ignored.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Throws ConfigError when `text` holds more than one document. Not YAML::LoadAll: the
// yaml-cpp of Debian 12 (0.7) never returns from it on a ',' outside a flow collection
// (e.g. a stray comma starting a document), its parser handing out an empty document at
// the same place again and again; here a document that starts where the one before it
// did is a syntax error.
void CheckSingleDocument(const std::string& text, const std::string& source_name) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts documents;
  while (documents.starts.size() < 2 && parser.HandleNextDocument(documents)) {
  }
  if (documents.starts.size() < 2) return;
  const YAML::Mark& second = documents.starts[1];
  if (second.pos == documents.starts[0].pos) {
    throw ConfigError(At(source_name, second) +
                      ": YAML syntax error: unexpected token (e.g. a ',' outside [ ] or { })");
  }
  throw ConfigError(At(source_name, second) + ": a second YAML document ('---'); a config file holds exactly one");
}

// "must be in (0, 1]", "must be > 0", "must be finite"
std::string MustBe(const std::string& range) {
  const bool interval = range[0] == '(' || range[0] == '[';
  return std::string("must be ") + (interval ? "in " : "") + range;
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw ConfigError(path + ": is a folder, not a YAML file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return LoadYamlString(text.str(), path);
}

YAML::Node LoadYamlString(const std::string& text, const std::string& source_name) {
  YAML::Node document;
  try {
    CheckSingleDocument(text, source_name);
    document = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(At(source_name, e.mark) + ": YAML syntax error: " + e.msg);
  }
  if (!document || document.IsNull()) throw ConfigError(source_name + ": empty document");
  CheckKeys(document, source_name);
  return document;
}

std::string Where(const std::string& file, const YAML::Node& node) {
  if (!node) return file;
  return At(file, node.Mark());
}

bool Range::Contains(double value) const {
  if (!std::isfinite(value)) return false;
  if (lo_open ? !(value > lo) : !(value >= lo)) return false;
  if (hi_open ? !(value < hi) : !(value <= hi)) return false;
  return true;
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

std::string Range::ToString() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "finite";
  if (!has_hi) return std::string(lo_open ? "> " : ">= ") + FormatNumber(lo);
  if (!has_lo) return std::string(hi_open ? "< " : "<= ") + FormatNumber(hi);
  return std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) + (hi_open ? ")" : "]");
}

StrictMap::StrictMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) {
    throw ConfigError(Where(file_, node_) + ": '" + (path_.empty() ? "<root>" : path_) +
                      "' must be a mapping of keys to values");
  }
  CheckKeys(node_, file_);  // maps built in code, not only loaded ones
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
    const std::string& key = entry.first.Scalar();
    if (!read_.count(key)) unread += (unread.empty() ? "" : ", ") + key;
  }
  return unread.empty() ? "" : " (unrecognised keys here: " + unread + ")";
}

YAML::Node StrictMap::Find(const std::string& key) const {
  read_.insert(key);
  return node_[key];
}

double StrictMap::RequiredNumber(const std::string& key, const Range& range) const {
  const double value = ReadScalar<double>(key);
  if (!range.Contains(value)) FailRange(key, value, range.ToString());
  return value;
}

double StrictMap::OptionalNumber(const std::string& key, double fallback, const Range& range) const {
  if (!Has(key)) {
    read_.insert(key);
    return fallback;
  }
  return RequiredNumber(key, range);
}

int StrictMap::RequiredInt(const std::string& key, int lo, int hi) const {
  const int value = Required<int>(key);
  if (value < lo || value > hi) {
    Fail(key, "'" + KeyPath(key) + "' = " + std::to_string(value) + " must be in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  }
  return value;
}

int StrictMap::OptionalInt(const std::string& key, int fallback, int lo, int hi) const {
  if (!Has(key)) {
    read_.insert(key);
    return fallback;
  }
  return RequiredInt(key, lo, hi);
}

std::vector<double> StrictMap::RequiredVector(const std::string& key, size_t size, const Range& range) const {
  const YAML::Node value = Find(key);
  if (!value) Fail("", "missing required key '" + KeyPath(key) + "'" + UnreadKeysHint());
  if (!value.IsSequence() || value.size() != size) {
    throw ConfigError(Where(file_, value) + ": key '" + KeyPath(key) + "' must be a list of " + std::to_string(size) +
                      " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < size; ++i) {
    double entry = 0.0;
    try {
      if (!value[i].IsScalar()) throw YAML::Exception(value[i].Mark(), "not a scalar");
      entry = value[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(Where(file_, value[i]) + ": entry " + std::to_string(i) + " of '" + KeyPath(key) +
                        "' is not a number");
    }
    if (!range.Contains(entry)) {
      throw ConfigError(Where(file_, value[i]) + ": entry " + std::to_string(i) + " of '" + KeyPath(key) +
                        "' = " + FormatNumber(entry) + " " + MustBe(range.ToString()));
    }
    out.push_back(entry);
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
    const std::string& key = entry.first.Scalar();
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

void StrictMap::FailRange(const std::string& key, double value, const std::string& range) const {
  Fail(key, "'" + KeyPath(key) + "' = " + FormatNumber(value) + " " + MustBe(range));
}

StrictMap SequenceEntry(const YAML::Node& sequence, size_t index, const std::string& file,
                        const std::string& parent_path) {
  return StrictMap(sequence[index], file, parent_path + "[" + std::to_string(index) + "]");
}

}  // namespace stride::config
