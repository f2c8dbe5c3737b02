#include "hmpc/mpc/miqp/bnb_types.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hmpc::mpc {
namespace {

template <typename T>
std::string Violation(std::string_view field, T value, std::string_view rule) {
  std::ostringstream out;
  out << "BnbSettings::" << field << " = " << value << "; must be " << rule;
  return out.str();
}

}  // namespace

std::optional<std::string> BnbSettings::Validate() const {
  // One rule per line, each written as !(in range) so that NaN fails it too.
  if (!(max_nodes > 0)) return Violation("max_nodes", max_nodes, "> 0");
  if (!(max_qp_solves >= 0)) return Violation("max_qp_solves", max_qp_solves, ">= 0");
  if (!(time_limit_s >= 0.0)) return Violation("time_limit_s", time_limit_s, ">= 0");
  if (!(progress_interval_s > 0.0)) {
    return Violation("progress_interval_s", progress_interval_s, "> 0");
  }
  if (!(absolute_gap >= 0.0)) return Violation("absolute_gap", absolute_gap, ">= 0");
  if (!(relative_gap >= 0.0 && relative_gap < 1.0)) {
    return Violation("relative_gap", relative_gap, "in [0, 1)");
  }
  if (!(integrality_tolerance > 0.0 && integrality_tolerance < 0.5)) {
    return Violation("integrality_tolerance", integrality_tolerance, "in (0, 0.5)");
  }
  if (!(binary_regularization >= 0.0 && binary_regularization <= 1e-2)) {
    return Violation("binary_regularization", binary_regularization, "in [0, 1e-2]");
  }
  if (!(node_selection == BnbNodeSelection::kDepthFirst ||
        node_selection == BnbNodeSelection::kBestBoundAfterDive)) {
    return Violation("node_selection", static_cast<int>(node_selection), "a BnbNodeSelection");
  }
  if (std::optional<std::string> qp_error = qp.Validate()) return "BnbSettings::qp: " + *qp_error;
  return std::nullopt;
}

std::string_view ToString(BnbStatus status) {
  switch (status) {  // no default: a new enumerator must be named here
    case BnbStatus::kNotSolved:
      return "not solved";
    case BnbStatus::kOptimal:
      return "optimal";
    case BnbStatus::kFeasible:
      return "feasible";
    case BnbStatus::kInfeasible:
      return "infeasible";
    case BnbStatus::kLimitNoSolution:
      return "limit without solution";
    case BnbStatus::kRelaxationFailed:
      return "relaxation failed";
    case BnbStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown BnbStatus";  // only reached through a bad cast
}

std::ostream& operator<<(std::ostream& out, BnbStatus status) {
  return out << ToString(status);
}

std::string BnbInfo::BriefReport() const {
  std::ostringstream out;
  out << "nodes " << nodes_explored << ", qp_solves " << qp_solves << ", qp_iterations "
      << qp_iterations << ", pruned " << nodes_pruned_by_bound << ", infeasible "
      << nodes_infeasible << ", incumbents " << incumbent_updates << ", depth " << max_depth
      << ", upper " << upper_bound << ", lower " << lower_bound << ", gap " << gap << ", hint "
      << (hint_feasible  ? "feasible"
          : hint_skipped ? "not needed"
                         : "not used")
      << ", time " << solve_time_s * 1e3 << " ms";
  if (!message.empty()) out << ", " << message;
  return out.str();
}

namespace internal {

double PruneTolerance(const BnbSettings& settings, double upper_bound) {
  if (!std::isfinite(upper_bound)) return settings.absolute_gap;
  return std::max(settings.absolute_gap,
                  settings.relative_gap * std::max(1.0, std::abs(upper_bound)));
}

double RelativeGap(double upper_bound, double lower_bound) {
  if (upper_bound == lower_bound) return 0.0;  // includes a proven infeasible +∞ = +∞
  if (!std::isfinite(upper_bound) || !std::isfinite(lower_bound)) return kInfinity;
  return std::max(0.0, upper_bound - lower_bound) / std::max(1.0, std::abs(upper_bound));
}

}  // namespace internal
}  // namespace hmpc::mpc
