#pragma once

/// @file
/// OMPL's process-wide state (seed, log level, output handler) set up for one
/// plan and restored afterwards. Internal.

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <ompl/util/Console.h>

namespace hmpc::planning::internal {

/// Collects OMPL's messages instead of printing them. log() may be called from
/// OMPL's worker threads (PRM*), hence the mutex.
class CapturingOutputHandler final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char* filename,
           int line) override;
  /// The messages so far, each as "<level>: <text>".
  [[nodiscard]] std::vector<std::string> messages() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

/// While alive: holds the process-wide planning mutex, has re-seeded OMPL with
/// `seed` (silencing the "random number generation already started" error,
/// which does not apply because every RNG of the plan is created afterwards),
/// and routes OMPL's warnings and errors to a CapturingOutputHandler. The
/// destructor restores the previous log level and output handler.
/// @pre seed > 0.
class ScopedOmplSession {
 public:
  explicit ScopedOmplSession(std::uint32_t seed);
  ~ScopedOmplSession();
  ScopedOmplSession(const ScopedOmplSession&) = delete;
  ScopedOmplSession& operator=(const ScopedOmplSession&) = delete;

  [[nodiscard]] std::vector<std::string> messages() const { return handler_.messages(); }

 private:
  std::unique_lock<std::mutex> lock_;
  ompl::msg::LogLevel previous_level_;
  CapturingOutputHandler handler_;
};

}  // namespace hmpc::planning::internal
