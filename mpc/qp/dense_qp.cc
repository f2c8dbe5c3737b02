#include "hmpc/mpc/qp/dense_qp.h"

#include <cmath>
#include <sstream>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

std::string SizeMismatch(const char* field, Eigen::Index rows, Eigen::Index cols,
                         Eigen::Index want_rows, Eigen::Index want_cols) {
  std::ostringstream out;
  out << "DenseQp::" << field << " is " << rows << "x" << cols << "; expected " << want_rows << "x"
      << want_cols << " (n = f.size(), m = A.rows())";
  return out.str();
}

// Index of the first non-finite entry of `m`, or -1.
template <typename Derived>
Eigen::Index FirstNonFinite(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!std::isfinite(m.derived().data()[i])) return i;
  }
  return -1;
}

}  // namespace

void CheckShapes(const DenseQp& qp) {
  const Eigen::Index n = qp.f.size();
  const Eigen::Index m = qp.A.rows();
  HMPC_THROW_UNLESS(qp.H.rows() == n && qp.H.cols() == n,
                    SizeMismatch("H", qp.H.rows(), qp.H.cols(), n, n));
  HMPC_THROW_UNLESS(qp.A.cols() == n || m == 0, SizeMismatch("A", m, qp.A.cols(), m, n));
  HMPC_THROW_UNLESS(qp.lower.size() == m, SizeMismatch("lower", qp.lower.size(), 1, m, 1));
  HMPC_THROW_UNLESS(qp.upper.size() == m, SizeMismatch("upper", qp.upper.size(), 1, m, 1));
  HMPC_THROW_UNLESS(qp.x_lower.size() == n, SizeMismatch("x_lower", qp.x_lower.size(), 1, n, 1));
  HMPC_THROW_UNLESS(qp.x_upper.size() == n, SizeMismatch("x_upper", qp.x_upper.size(), 1, n, 1));
}

// Allocation-free when the data are good: a stream is built only for a message.
std::optional<std::string> FindDataError(const DenseQp& qp) {
  if (const Eigen::Index k = FirstNonFinite(qp.H); k >= 0) {
    std::ostringstream out;
    out << "DenseQp::H(" << k % qp.H.rows() << ", " << k / qp.H.rows() << ") = " << qp.H.data()[k]
        << "; must be finite";
    return out.str();
  }
  if (const Eigen::Index k = FirstNonFinite(qp.A); k >= 0) {
    std::ostringstream out;
    out << "DenseQp::A(" << k % qp.A.rows() << ", " << k / qp.A.rows() << ") = " << qp.A.data()[k]
        << "; must be finite";
    return out.str();
  }
  return FindVectorDataError(qp);
}

std::optional<std::string> FindVectorDataError(const DenseQp& qp) {
  if (const Eigen::Index k = FirstNonFinite(qp.f); k >= 0) {
    std::ostringstream out;
    out << "DenseQp::f(" << k << ") = " << qp.f(k) << "; must be finite";
    return out.str();
  }
  const auto check_pair = [](const char* lower_name, const char* upper_name,
                             const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper) -> std::optional<std::string> {
    for (Eigen::Index i = 0; i < lower.size(); ++i) {
      const double l = lower(i);
      const double u = upper(i);
      if (std::isnan(l) || std::isnan(u) || !(l <= u) || l == HUGE_VAL || u == -HUGE_VAL) {
        std::ostringstream out;
        out << "DenseQp::" << lower_name << "(" << i << ") = " << l << ", " << upper_name << "("
            << i << ") = " << u << "; must be non-NaN with lower <= upper, lower < +inf, "
            << "upper > -inf";
        return out.str();
      }
    }
    return std::nullopt;
  };
  if (auto error = check_pair("lower", "upper", qp.lower, qp.upper)) return error;
  return check_pair("x_lower", "x_upper", qp.x_lower, qp.x_upper);
}

}  // namespace hmpc::mpc
