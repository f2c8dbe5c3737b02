#include "hmpc/mpc/miqp/miqp.h"

#include <cmath>
#include <sstream>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

std::string Shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

}  // namespace

void CheckShapes(const Miqp& problem) {
  const Eigen::Index n = problem.f.size();
  const Eigen::Index m = problem.A.rows();
  HMPC_THROW_UNLESS(problem.H.rows() == n && problem.H.cols() == n,
                    "Miqp::H is " + Shape(problem.H) + "; expected " + std::to_string(n) + "x" +
                        std::to_string(n) + " (size of f)");
  HMPC_THROW_UNLESS(problem.A.cols() == n || (m == 0 && problem.A.cols() == 0),
                    "Miqp::A is " + Shape(problem.A) + "; expected " + std::to_string(n) +
                        " columns (size of f)");
  HMPC_THROW_UNLESS(problem.lower.size() == m && problem.upper.size() == m,
                    "Miqp::lower/upper have sizes " + std::to_string(problem.lower.size()) + "/" +
                        std::to_string(problem.upper.size()) + "; expected " + std::to_string(m) +
                        " (rows of A)");
  HMPC_THROW_UNLESS(problem.x_lower.size() == n && problem.x_upper.size() == n,
                    "Miqp::x_lower/x_upper have sizes " + std::to_string(problem.x_lower.size()) +
                        "/" + std::to_string(problem.x_upper.size()) + "; expected " +
                        std::to_string(n));
  HMPC_THROW_UNLESS(problem.variable_names.empty() ||
                        static_cast<Eigen::Index>(problem.variable_names.size()) == n,
                    "Miqp::variable_names has " + std::to_string(problem.variable_names.size()) +
                        " names; expected 0 or " + std::to_string(n));
  HMPC_THROW_UNLESS(
      problem.row_names.empty() || static_cast<Eigen::Index>(problem.row_names.size()) == m,
      "Miqp::row_names has " + std::to_string(problem.row_names.size()) + " names; expected 0 or " +
          std::to_string(m));
  int previous = -1;
  for (const int index : problem.binary_indices) {
    HMPC_THROW_UNLESS(index > previous && index < n,
                      "Miqp::binary_indices must be increasing and < " + std::to_string(n) +
                          "; found " + std::to_string(index) + " after " +
                          std::to_string(previous));
    previous = index;
  }
}

std::optional<std::string> FindDataError(const Miqp& problem) {
  std::ostringstream out;
  if (!problem.H.allFinite()) return "Miqp::H has a non-finite entry";
  if (!problem.f.allFinite()) return "Miqp::f has a non-finite entry";
  if (!std::isfinite(problem.constant)) return "Miqp::constant is not finite";
  if (!problem.A.allFinite()) return "Miqp::A has a non-finite entry";
  for (Eigen::Index i = 0; i < problem.lower.size(); ++i) {
    const double lo = problem.lower[i];
    const double up = problem.upper[i];
    if (std::isnan(lo) || std::isnan(up) || !(lo <= up) || lo == kInfinity || up == -kInfinity) {
      out << "Miqp row " << i << ": bounds [" << lo << ", " << up << "] are not an interval";
      return out.str();
    }
  }
  for (Eigen::Index i = 0; i < problem.x_lower.size(); ++i) {
    const double lo = problem.x_lower[i];
    const double up = problem.x_upper[i];
    if (std::isnan(lo) || std::isnan(up) || !(lo <= up) || lo == kInfinity || up == -kInfinity) {
      out << "Miqp variable " << i << ": bounds [" << lo << ", " << up << "] are not an interval";
      return out.str();
    }
  }
  for (const int index : problem.binary_indices) {
    if (!(problem.x_lower[index] >= 0.0 && problem.x_upper[index] <= 1.0)) {
      out << "Miqp binary variable " << index << ": bounds [" << problem.x_lower[index] << ", "
          << problem.x_upper[index] << "] are not within [0, 1]";
      return out.str();
    }
  }
  return std::nullopt;
}

}  // namespace hmpc::mpc
