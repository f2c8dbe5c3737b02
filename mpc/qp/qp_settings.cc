#include "hmpc/mpc/qp/qp_settings.h"

#include <sstream>
#include <string_view>

namespace hmpc::mpc {
namespace {

std::string Violation(std::string_view field, double value, std::string_view rule) {
  std::ostringstream out;
  out << "QpSettings::" << field << " = " << value << "; must be " << rule;
  return out.str();
}

}  // namespace

std::optional<std::string> QpSettings::Validate() const {
  // One rule per line, each written as !(in range) so that NaN fails it too.
  if (!(max_iterations > 0)) return Violation("max_iterations", max_iterations, "> 0");
  if (!(time_limit_s >= 0.0)) return Violation("time_limit_s", time_limit_s, ">= 0");
  if (!(primal_tolerance > 0.0)) return Violation("primal_tolerance", primal_tolerance, "> 0");
  if (!(dual_tolerance > 0.0)) return Violation("dual_tolerance", dual_tolerance, "> 0");
  if (!(dependence_tolerance > 0.0 && dependence_tolerance < 1.0)) {
    return Violation("dependence_tolerance", dependence_tolerance, "in (0, 1)");
  }
  if (!(hessian_pivot_tolerance >= 0.0 && hessian_pivot_tolerance < 1.0)) {
    return Violation("hessian_pivot_tolerance", hessian_pivot_tolerance, "in [0, 1)");
  }
  if (!(kkt_tolerance > 0.0 && kkt_tolerance < 1.0)) {
    return Violation("kkt_tolerance", kkt_tolerance, "in (0, 1)");
  }
  if (!(certificate_tolerance > 0.0 && certificate_tolerance < 1.0)) {
    return Violation("certificate_tolerance", certificate_tolerance, "in (0, 1)");
  }
  return std::nullopt;
}

}  // namespace hmpc::mpc
