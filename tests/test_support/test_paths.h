// Paths the tests need: the source tree (models/, scenarios/, config/), the build's
// executables, and a fresh scratch folder per test.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace stride::testing {

inline std::string SourcePath(const std::string& relative) { return std::string(STRIDE_SOURCE_DIR) + "/" + relative; }
inline std::string BinPath(const std::string& name) { return std::string(STRIDE_BINARY_DIR) + "/bin/" + name; }
// The whole file as bytes ("" if it cannot be read).
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
// <build>/test_scratch/<suite>.<test>/, emptied first.
inline std::string ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(STRIDE_BINARY_DIR) / "test_scratch" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// A fresh path for a Unix socket: sun_path holds 108 bytes and the scratch folder of a
// deep checkout is longer, so sockets go to /tmp/stride-test-<pid>-<n>.sock (removed first).
inline std::string SocketPath() {
  static int counter = 0;
  const std::string path = "/tmp/stride-test-" + std::to_string(::getpid()) + "-" + std::to_string(++counter) + ".sock";
  std::filesystem::remove(path);
  return path;
}

}  // namespace stride::testing
