#include "hmpc/planning/guide_settings.h"

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

namespace hmpc::planning {
namespace {

constexpr std::array<std::pair<GuideAlgorithm, std::string_view>, 5> kAlgorithmNames = {{
    {GuideAlgorithm::kRrtConnect, "rrtconnect"},
    {GuideAlgorithm::kRrtStar, "rrtstar"},
    {GuideAlgorithm::kPrmStar, "prmstar"},
    {GuideAlgorithm::kBitStar, "bitstar"},
    {GuideAlgorithm::kInformedRrtStar, "informedrrtstar"},
}};

template <typename T>
std::string Violation(std::string_view field, T value, std::string_view rule) {
  std::ostringstream out;
  out.precision(17);
  out << "GuideSettings::" << field << " = " << value << "; must be " << rule;
  return out.str();
}

}  // namespace

std::string_view ToString(GuideAlgorithm algorithm) {
  switch (algorithm) {
    case GuideAlgorithm::kRrtConnect:
    case GuideAlgorithm::kRrtStar:
    case GuideAlgorithm::kPrmStar:
    case GuideAlgorithm::kBitStar:
    case GuideAlgorithm::kInformedRrtStar:
      for (const auto& [value, name] : kAlgorithmNames) {
        if (value == algorithm) return name;
      }
      break;
  }
  return "unknown";  // only for a value cast from an out-of-range integer
}

std::ostream& operator<<(std::ostream& out, GuideAlgorithm algorithm) {
  return out << ToString(algorithm);
}

std::optional<GuideAlgorithm> ParseGuideAlgorithm(std::string_view name) {
  for (const auto& [value, spelling] : kAlgorithmNames) {
    if (spelling == name) return value;
  }
  return std::nullopt;
}

std::int64_t GuideSettings::EffectiveMaxIterations() const {
  if (max_iterations > 0) return max_iterations;
  switch (algorithm) {
    case GuideAlgorithm::kRrtConnect:
      return 100000;
    case GuideAlgorithm::kRrtStar:
      return 2000;
    case GuideAlgorithm::kPrmStar:
      return 5000;
    case GuideAlgorithm::kBitStar:
      return 10000;
    case GuideAlgorithm::kInformedRrtStar:
      return 2000;
  }
  return 2000;  // only for a value cast from an out-of-range integer (Validate() rejects it)
}

std::optional<std::string> GuideSettings::Validate() const {
  // One rule per line, each written as !(in range) so that NaN fails it too.
  if (!ParseGuideAlgorithm(ToString(algorithm))) {
    return Violation("algorithm", static_cast<int>(algorithm), "a GuideAlgorithm enumerator");
  }
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0)) {
    return Violation("time_limit_s", time_limit_s, "finite and > 0");
  }
  if (!(max_iterations >= 0)) return Violation("max_iterations", max_iterations, ">= 0");
  if (!(seed > 0)) return Violation("seed", seed, "> 0");
  if (!(std::isfinite(range_m) && range_m >= 0.0)) {
    return Violation("range_m", range_m, "finite and >= 0");
  }
  if (!(std::isfinite(robot_radius_m) && robot_radius_m >= 0.0)) {
    return Violation("robot_radius_m", robot_radius_m, "finite and >= 0");
  }
  if (!(tauten_sweeps >= 0)) return Violation("tauten_sweeps", tauten_sweeps, ">= 0");
  if (!(attempts >= 1)) return Violation("attempts", attempts, ">= 1");
  for (int a = 0; a < 3; ++a) {
    if (!(axis_speed_m_s[static_cast<std::size_t>(a)] > 0.0)) {
      return Violation("axis_speed_m_s[" + std::to_string(a) + "]",
                       axis_speed_m_s[static_cast<std::size_t>(a)], "> 0 (+inf allowed)");
    }
  }
  return std::nullopt;
}

}  // namespace hmpc::planning
