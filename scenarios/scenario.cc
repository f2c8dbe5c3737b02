#include "hmpc/scenarios/scenario.h"

#include <unistd.h>

namespace hmpc::scenarios {
namespace {

template <typename Enum, std::size_t N>
std::optional<Enum> ParseBySpelling(std::string_view text, const Enum (&values)[N]) {
  for (const Enum value : values) {
    if (ToString(value) == text) return value;
  }
  return std::nullopt;
}

}  // namespace

int EffectiveAttempts(const PlannerConfig& planner) {
  if (planner.attempts > 0) return planner.attempts;
  return planner.algorithm == GuideAlgorithm::kRrtConnect ? 8 : 1;
}

std::string_view ToString(PointForm value) {
  switch (value) {
    case PointForm::kPosition:
      return "position";
    case PointForm::kState:
      return "state";
  }
  return "?";
}

std::string_view ToString(InputUnits value) {
  switch (value) {
    case InputUnits::kModel:
      return "model";
    case InputUnits::kDegrees:
      return "degrees";
  }
  return "?";
}

std::string_view ToString(LimitSource value) {
  switch (value) {
    case LimitSource::kModel:
      return "model";
    case LimitSource::kFile:
      return "file";
    case LimitSource::kOff:
      return "none";
  }
  return "?";
}

std::ostream& operator<<(std::ostream& out, PointForm value) {
  return out << ToString(value);
}
std::ostream& operator<<(std::ostream& out, InputUnits value) {
  return out << ToString(value);
}
std::ostream& operator<<(std::ostream& out, LimitSource value) {
  return out << ToString(value);
}

std::optional<Formulation> ParseFormulation(std::string_view text) {
  static constexpr Formulation kValues[] = {Formulation::kPaper, Formulation::kAvoid};
  return ParseBySpelling(text, kValues);
}

std::optional<TerminalKind> ParseTerminal(std::string_view text) {
  static constexpr TerminalKind kValues[] = {TerminalKind::kEquality, TerminalKind::kCost};
  return ParseBySpelling(text, kValues);
}

std::optional<CostReference> ParseReference(std::string_view text) {
  static constexpr CostReference kValues[] = {CostReference::kGoal, CostReference::kGuideVertex,
                                              CostReference::kGuideProgress};
  return ParseBySpelling(text, kValues);
}

std::optional<WarmStartStrategy> ParseWarmStart(std::string_view text) {
  static constexpr WarmStartStrategy kValues[] = {
      WarmStartStrategy::kNone, WarmStartStrategy::kGuide, WarmStartStrategy::kShift,
      WarmStartStrategy::kGuideAndShift};
  return ParseBySpelling(text, kValues);
}

double EffectiveMemoryLimitMb(const SolverConfig& solver) {
  if (solver.memory_limit_mb > 0.0) return solver.memory_limit_mb;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 4096.0;
  return 0.5 * static_cast<double>(pages) * static_cast<double>(page_size) / (1024.0 * 1024.0);
}

}  // namespace hmpc::scenarios
