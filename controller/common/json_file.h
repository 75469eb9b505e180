// JSON reports (metrics.json, controller_summary.json, sim_summary.json, summaries) are
// nlohmann::ordered_json values: keys keep insertion order, so a report reads in the
// order it was built. This header adds the project's way to print, write and read them.
// Not for the real-time path (all of it allocates, most of it throws).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace stride::common {

// `j` with two-space indentation and a final newline. Numbers print with the shortest
// text that reads back to the same double; NaN and +-inf print as null (JSON has no
// non-finite numbers). Bytes that are not UTF-8 print as U+FFFD instead of throwing,
// so a process message with stray bytes cannot cost a report.
std::string DumpJson(const nlohmann::ordered_json& j);

// The JSON value in the file at `path`. Throws std::runtime_error naming the path if
// the file cannot be opened or is not JSON.
nlohmann::json ReadJsonFile(const std::string& path);

// Writes `content` to `<path>.partial` and renames it onto `path`, so the file is
// either complete or absent (a reader never sees half of it). Throws
// std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace stride::common
