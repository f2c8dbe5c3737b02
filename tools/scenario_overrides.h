#pragma once

/// @file
/// The scenario overrides of the commands that take a scenario file: one
/// `--option VALUE` per scenarios::OverridableKeys() entry (`--horizon 10`,
/// `--warm-start none`, ...), applied after loading with the file's rules.

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace hmpc::tools {

class ScenarioOverrideOptions {
 public:
  /// Adds the options to `cmd`, except those whose option name is in `skip`.
  /// Call once; the object must outlive the parse (CLI11 writes into it).
  void AddTo(CLI::App* cmd, const std::vector<std::string>& skip = {});

  /// (option, value) for every option the user gave, in OverridableKeys() order.
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> Given() const;

 private:
  std::vector<std::string> values_;    // one per OverridableKeys() entry
  std::vector<CLI::Option*> options_;  // null for a skipped key
};

}  // namespace hmpc::tools
