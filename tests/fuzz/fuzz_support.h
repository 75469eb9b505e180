// Shared by the libFuzzer targets of tests/fuzz/: the loaders under test read files, so
// each input is written to a file of its own scratch folder and loaded from there, through
// the same entry point stride-controller and the runner use (no copy of the parsing).
// Not thread-safe: libFuzzer runs one input at a time per process.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace stride::fuzz {

// A scratch folder of this process, removed at exit (a crash leaves it behind in $TMPDIR).
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() / ("stride-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(ScratchDir(), ignored);
    });
    return d;
  }();
  return dir;
}

// Writes `bytes` to <scratch>/<name> (replacing it) and returns the path.
inline std::string WriteInputFile(const std::string& name, std::string_view bytes) {
  const std::string path = (ScratchDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// A broken contract found by a property check (not by a sanitizer): report and abort,
// so libFuzzer saves the input as a crash.
[[noreturn]] inline void Violation(const std::string& what) {
  std::fprintf(stderr, "fuzz: contract violated: %s\n", what.c_str());
  std::abort();
}

// A loader's rejection must name the file it read (strict_yaml.h: file:line:col).
inline void ExpectNamesFile(const std::exception& e, const std::string& path) {
  if (std::string_view(e.what()).find(path) == std::string_view::npos) {
    Violation(std::string("error message does not name the file '") + path + "': " + e.what());
  }
}

}  // namespace stride::fuzz
