#pragma once

/// @file
/// The scenario tests' valid file (kValid) and their helpers: a variant of it,
/// a load, the message of a load's or an override's ScenarioError, files.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "hmpc/scenarios/load_scenario.h"

namespace hmpc::scenarios::test {

inline constexpr double kPi = 3.14159265358979323846;

// A valid scenario; the line numbers in the expected messages below refer to it.
inline const std::string kValid =
    "name: test_box\n"                 //  1
    "model: r50\n"                     //  2
    "sample_time: 1.0\n"               //  3
    "start:\n"                         //  4
    "  position: [5, 5, 5]\n"          //  5
    "goal:\n"                          //  6
    "  position: [80, 80, 80]\n"       //  7
    "input:\n"                         //  8
    "  lower: [-30, -30, -30, -30]\n"  //  9
    "  upper: [30, 30, 30, 30]\n"      // 10
    "workspace:\n"                     // 11
    "  min: [0, 0, 0]\n"               // 12
    "  max: [100, 100, 100]\n"         // 13
    "obstacles:\n"                     // 14
    "  - name: block\n"                // 15
    "    min: [40, 40, 40]\n"          // 16
    "    max: [60, 60, 60]\n";         // 17

// kValid with `from` (which must occur exactly once) replaced by `to`.
inline std::string With(const std::string& from, const std::string& to) {
  const std::size_t at = kValid.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(kValid.find(from, at + 1), std::string::npos) << from;
  std::string text = kValid;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

inline Scenario Load(const std::string& text) {
  return LoadScenarioFromString(text, "test.yaml", "");
}

// The full message of the ScenarioError that loading `text` throws, or "" if it loads.
inline std::string ErrorOf(const std::string& text) {
  try {
    static_cast<void>(Load(text));
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

inline std::string OverrideErrorOf(Scenario scenario, const std::string& option,
                                   const std::string& value) {
  try {
    ApplyOverride(&scenario, option, value);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(HMPC_SOURCE_DIR) + "/" + relative;
}

// A fresh directory for files a test writes.
inline std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / ("hmpc_load_scenario_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

}  // namespace hmpc::scenarios::test
