#include "hmpc/mpc/qp/qp_status.h"

namespace hmpc::mpc {

std::string_view ToString(QpStatus status) {
  switch (status) {  // no default: a new enumerator must be named here
    case QpStatus::kNotSolved:
      return "not solved";
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kCutoff:
      return "cutoff";
    case QpStatus::kIterationLimit:
      return "iteration limit";
    case QpStatus::kTimeLimit:
      return "time limit";
    case QpStatus::kNonConvex:
      return "non-convex";
    case QpStatus::kNumericalError:
      return "numerical error";
    case QpStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown QpStatus";  // only reached through a bad cast
}

std::ostream& operator<<(std::ostream& out, QpStatus status) {
  return out << ToString(status);
}

}  // namespace hmpc::mpc
