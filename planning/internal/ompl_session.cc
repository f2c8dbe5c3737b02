#include "hmpc/planning/internal/ompl_session.h"

#include <ompl/util/RandomNumbers.h>

namespace hmpc::planning::internal {
namespace {

std::mutex& PlanningMutex() {
  static std::mutex mutex;
  return mutex;
}

const char* LevelName(ompl::msg::LogLevel level) {
  switch (level) {  // a third-party enum, hence the default
    case ompl::msg::LOG_DEV2:
    case ompl::msg::LOG_DEV1:
    case ompl::msg::LOG_DEBUG:
      return "debug";
    case ompl::msg::LOG_INFO:
      return "info";
    case ompl::msg::LOG_WARN:
      return "warning";
    case ompl::msg::LOG_ERROR:
      return "error";
    default:
      return "message";
  }
}

}  // namespace

void CapturingOutputHandler::log(const std::string& text, ompl::msg::LogLevel level,
                                 const char* /*filename*/, int /*line*/) {
  const std::lock_guard<std::mutex> lock(mutex_);
  messages_.push_back(std::string(LevelName(level)) + ": " + text);
}

std::vector<std::string> CapturingOutputHandler::messages() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return messages_;
}

ScopedOmplSession::ScopedOmplSession(std::uint32_t seed)
    : lock_(PlanningMutex()), previous_level_(ompl::msg::getLogLevel()) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::useOutputHandler(&handler_);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

ScopedOmplSession::~ScopedOmplSession() {
  ompl::msg::setLogLevel(previous_level_);
  ompl::msg::restorePreviousOutputHandler();
}

}  // namespace hmpc::planning::internal
