// The folders the runner writes, and the rules that keep it inside the results folder:
//
//   <results>/<scenario>/<run>/                  stride run
//   <results>/batch/<name>/                      stride batch (runs inside)
//   <results>/sweeps/<sweep>/<name>/             stride sweep (staged in <name>.partial/)
//
// Every name that comes from the user (--run, --name, a scenario's or a sweep's file
// name) is one folder name: CheckFolderName refuses anything else. Every folder the
// runner creates holds a marker file, kRunMarker, naming its kind; an existing folder
// is replaced (removed, then made again) only when it holds the marker of the same
// kind and lies inside the results folder it is meant for. Violations are bad input:
// config::ConfigError (exit 2), thrown before anything is written or removed.
#pragma once

#include <string>

namespace stride::runner {

inline constexpr char kRunMarker[] = ".stride-run";
inline constexpr size_t kMaxFolderNameLength = 100;

enum class FolderKind { kRun, kBatch, kSweep };

// "" when `name` is a valid folder name, else what is wrong with it. Valid: 1 to
// kMaxFolderNameLength characters from [A-Za-z0-9._+-], starting with a letter, a
// digit or '_' (so not '.', '..', a hidden name or an option-like '-x'); no '/', no NUL.
std::string FolderNameProblem(const std::string& name);

// Throws config::ConfigError "<option> '<name>' is not a valid name: <problem>" when
// FolderNameProblem(name) is not "" (bytes outside printable ASCII shown as \xNN).
// `option` says where the name came from (e.g. "--run", "--name", "scenario file name").
void CheckFolderName(const std::string& option, const std::string& name);

// True when `dir` holds the marker of `kind` (a regular file, not a link).
bool HasRunMarker(const std::string& dir, FolderKind kind);

// Throws config::ConfigError unless `dir` may be (re)created as a folder of `kind`:
// it lies strictly inside `results_root` (both as written, made absolute, and with
// links resolved), and
// either does not exist or is a real folder (not a link) with the marker of `kind`.
// Removes and writes nothing.
void CheckReplaceable(const std::string& results_root, const std::string& dir, FolderKind kind);

// CheckReplaceable, then removes `dir` if it exists.
void RemoveRunFolder(const std::string& results_root, const std::string& dir, FolderKind kind);

// RemoveRunFolder, then creates `dir` (and its parents) and
// writes its marker. Returns the absolute path.
std::string CreateRunFolder(const std::string& results_root, const std::string& dir, FolderKind kind);

// Writes the marker of `kind` into the existing folder `dir`.
void WriteRunMarker(const std::string& dir, FolderKind kind);

}  // namespace stride::runner
