#include "tools/runner/run_folders.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "config/strict_yaml.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

const char* KindName(FolderKind kind) {
  switch (kind) {
    case FolderKind::kRun: return "run";
    case FolderKind::kBatch: return "batch";
    case FolderKind::kSweep: return "sweep";
  }
  return "?";
}

// The marker's first line; the rest is for a person who finds the file.
std::string MarkerLine(FolderKind kind) { return std::string("stride ") + KindName(kind) + " folder"; }

bool IsAlnum(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); }

// True when `inner` names a path strictly below `outer` (both absolute and normal).
bool StrictlyInside(const fs::path& outer, const fs::path& inner) {
  const fs::path relative = inner.lexically_relative(outer);
  return !relative.empty() && relative != "." && *relative.begin() != "..";
}

}  // namespace

std::string FolderNameProblem(const std::string& name) {
  if (name.empty()) return "it is empty";
  if (name.size() > kMaxFolderNameLength) {
    return "it is " + std::to_string(name.size()) + " characters long (at most " +
           std::to_string(kMaxFolderNameLength) + ")";
  }
  if (name.find('/') != std::string::npos) return "it holds a '/': it must be one folder name, not a path";
  if (name.find('\0') != std::string::npos) return "it holds a NUL character";
  if (name == "." || name == "..") return "'.' and '..' are not folder names";
  if (!IsAlnum(name.front()) && name.front() != '_') {
    return "it must start with a letter, a digit or '_'";
  }
  for (const char c : name) {
    if (IsAlnum(c) || c == '.' || c == '_' || c == '-' || c == '+') continue;
    const auto byte = static_cast<unsigned char>(c);
    char shown[16];
    if (byte >= 0x20 && byte < 0x7f) {
      std::snprintf(shown, sizeof(shown), "'%c'", c);
    } else {
      std::snprintf(shown, sizeof(shown), "byte 0x%02x", byte);
    }
    return std::string("it holds ") + shown + ": only letters, digits and . _ - + are allowed";
  }
  return "";
}

void CheckFolderName(const std::string& option, const std::string& name) {
  const std::string problem = FolderNameProblem(name);
  if (problem.empty()) return;
  std::string shown;  // the name as typed, bytes outside printable ASCII as \xNN
  for (const char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    char escaped[8];
    std::snprintf(escaped, sizeof(escaped), "\\x%02x", byte);
    shown += byte >= 0x20 && byte < 0x7f ? std::string(1, c) : std::string(escaped);
  }
  throw config::ConfigError(option + " '" + shown + "' is not a valid name: " + problem);
}

bool HasRunMarker(const std::string& dir, FolderKind kind) {
  const fs::path marker = fs::path(dir) / kRunMarker;
  std::error_code error;
  if (!fs::is_regular_file(fs::symlink_status(marker, error))) return false;
  std::ifstream in(marker);
  std::string first_line;
  std::getline(in, first_line);
  return first_line == MarkerLine(kind);
}

void CheckReplaceable(const std::string& results_root, const std::string& dir, FolderKind kind) {
  const fs::path root = fs::absolute(results_root).lexically_normal();
  const fs::path target = fs::absolute(dir).lexically_normal();
  const std::string what = std::string("the ") + KindName(kind) + " folder " + target.string();
  if (!StrictlyInside(root, target) || !StrictlyInside(fs::weakly_canonical(root), fs::weakly_canonical(target))) {
    throw config::ConfigError(what + " is not inside the results folder " + root.string() +
                              "; the runner writes only there");
  }
  std::error_code error;
  const fs::file_status status = fs::symlink_status(target, error);
  if (!fs::exists(status)) return;
  if (fs::is_symlink(status) || !fs::is_directory(status)) {
    throw config::ConfigError(what + " exists and is not a folder (a file or a link): not replacing it");
  }
  if (!HasRunMarker(target.string(), kind)) {
    throw config::ConfigError(what + " exists and was not made by stride " + KindName(kind) + " (no " + kRunMarker +
                              " marker of a " + KindName(kind) +
                              " in it): not replacing it; choose another name or move it away");
  }
}

void RemoveRunFolder(const std::string& results_root, const std::string& dir, FolderKind kind) {
  CheckReplaceable(results_root, dir, kind);
  fs::remove_all(fs::absolute(dir));
}

std::string CreateRunFolder(const std::string& results_root, const std::string& dir, FolderKind kind) {
  RemoveRunFolder(results_root, dir, kind);
  const fs::path target = fs::absolute(dir).lexically_normal();
  fs::create_directories(target);
  WriteRunMarker(target.string(), kind);
  return target.string();
}

void WriteRunMarker(const std::string& dir, FolderKind kind) {
  std::ofstream out(fs::path(dir) / kRunMarker);
  out << MarkerLine(kind) << "\n"
      << "# written by stride: a rerun under the same name may replace this folder\n";
  if (!out) throw std::runtime_error(dir + ": cannot write " + kRunMarker);
}

}  // namespace stride::runner
