#pragma once

/// @file
/// Random QPs for the QP solver tests, built from a chosen optimum (so the
/// answer is known) or from a chosen infeasibility, and an independent KKT check.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc::testing_qp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A QP with a known optimum x_star.
struct KnownQp {
  DenseQp qp;
  Eigen::VectorXd x_star;
};

class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(engine_); }
  int Int(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(engine_); }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  Eigen::VectorXd Vector(int n, double scale = 1.0) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = Uniform(-scale, scale);
    return v;
  }
  Eigen::MatrixXd Matrix(int rows, int cols) {
    Eigen::MatrixXd a(rows, cols);
    for (int j = 0; j < cols; ++j) a.col(j) = Vector(rows);
    return a;
  }

 private:
  std::mt19937 engine_;
};

/// Options of MakeKnownQp: how degenerate the problem is.
struct Shape {
  int n = 5;
  int m = 5;
  double p_active = 0.4;           ///< Chance that a row / bound is active at x_star.
  double p_zero_multiplier = 0.2;  ///< Chance that an active one has a zero multiplier.
  double p_equality = 0.1;
  double p_duplicate = 0.0;  ///< Chance that a row repeats (a multiple of) an earlier row.
  double p_zero_row = 0.0;
  double p_bound = 0.5;        ///< Chance that x_j has finite bounds.
  double hessian_shift = 0.1;  ///< H = B Bᵀ + shift·I.
};

/// Builds a QP whose optimum is x_star by choosing the active set and the
/// multipliers first and then f = -H x* - Aᵀy - z, so that the KKT conditions
/// hold at x_star (H is positive definite, so x_star is the unique optimum).
inline KnownQp MakeKnownQp(unsigned seed, const Shape& shape) {
  Random rng(seed);
  const int n = shape.n;
  const int m = shape.m;
  KnownQp out;
  DenseQp& qp = out.qp;
  out.x_star = rng.Vector(n, 2.0);
  const Eigen::MatrixXd B = rng.Matrix(n, n);
  qp.H = B * B.transpose() + shape.hessian_shift * Eigen::MatrixXd::Identity(n, n);
  qp.A = rng.Matrix(m, n);
  for (int i = 0; i < m; ++i) {
    if (i > 0 && rng.Chance(shape.p_duplicate)) {
      const double factor = rng.Chance(0.5) ? 1.0 : rng.Uniform(-3.0, 3.0);
      qp.A.row(i) = factor * qp.A.row(rng.Int(0, i - 1));
    } else if (rng.Chance(shape.p_zero_row)) {
      qp.A.row(i).setZero();
    }
  }
  qp.lower.resize(m);
  qp.upper.resize(m);
  qp.x_lower.resize(n);
  qp.x_upper.resize(n);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  // Sets [lo, hi] around value; active ones get a multiplier of the right sign.
  const auto make_side = [&](double value, bool zero_normal, double* lo, double* hi,
                             double* multiplier) {
    const double r = rng.Uniform(0.0, 1.0);
    if (r < shape.p_equality) {
      *lo = *hi = value;
      *multiplier =
          zero_normal || rng.Chance(shape.p_zero_multiplier) ? 0.0 : rng.Uniform(-2.0, 2.0);
    } else if (r < shape.p_equality + shape.p_active) {
      const bool at_lower = rng.Chance(0.5);
      const double other = rng.Chance(0.3) ? kInf : rng.Uniform(0.1, 2.0);
      const double weight =
          zero_normal || rng.Chance(shape.p_zero_multiplier) ? 0.0 : rng.Uniform(0.1, 2.0);
      if (at_lower) {
        *lo = value;
        *hi = value + other;
        *multiplier = -weight;
      } else {
        *hi = value;
        *lo = value - other;
        *multiplier = weight;
      }
    } else {
      *lo = rng.Chance(0.2) ? -kInf : value - rng.Uniform(0.05, 2.0);
      *hi = rng.Chance(0.2) ? kInf : value + rng.Uniform(0.05, 2.0);
      *multiplier = 0.0;
    }
  };
  const Eigen::VectorXd ax = qp.A * out.x_star;
  for (int i = 0; i < m; ++i) {
    make_side(ax(i), qp.A.row(i).isZero(0.0), &qp.lower(i), &qp.upper(i), &y(i));
  }
  for (int j = 0; j < n; ++j) {
    if (rng.Chance(shape.p_bound)) {
      make_side(out.x_star(j), false, &qp.x_lower(j), &qp.x_upper(j), &z(j));
    } else {
      qp.x_lower(j) = -kInf;
      qp.x_upper(j) = kInf;
    }
  }
  qp.f = -qp.H * out.x_star - qp.A.transpose() * y - z;
  return out;
}

/// Largest violation of the KKT conditions by (x, y, z), computed from the data
/// alone, each term scaled to be comparable with `tolerance`. Empty if all pass.
inline ::testing::AssertionResult SatisfiesKkt(const DenseQp& qp, const QpResult& result,
                                               double tolerance) {
  const Eigen::VectorXd& x = result.x;
  const Eigen::VectorXd& y = result.row_multipliers;
  const Eigen::VectorXd& z = result.bound_multipliers;
  const Eigen::VectorXd ax = qp.A * x;
  const Eigen::VectorXd grad = qp.H * x + qp.f;
  const double scale = 1.0 + grad.lpNorm<Eigen::Infinity>() + y.lpNorm<Eigen::Infinity>() +
                       z.lpNorm<Eigen::Infinity>();
  std::ostringstream why;
  const Eigen::VectorXd stationarity = grad + qp.A.transpose() * y + z;
  if (stationarity.lpNorm<Eigen::Infinity>() > tolerance * scale) {
    why << "stationarity residual " << stationarity.lpNorm<Eigen::Infinity>() << "; ";
  }
  const auto check = [&](const char* what, int i, double value, double lo, double hi,
                         double multiplier) {
    if (value < lo - tolerance * (1 + std::abs(lo)) ||
        value > hi + tolerance * (1 + std::abs(hi))) {
      why << what << " " << i << " = " << value << " outside [" << lo << ", " << hi << "]; ";
    }
    const double mscale = tolerance * scale;
    // Dual feasibility and complementarity: a positive multiplier needs the upper side
    // active, a negative one the lower side.
    if (multiplier > mscale && (!std::isfinite(hi) || multiplier * (hi - value) > mscale)) {
      why << what << " " << i << " multiplier " << multiplier << " but distance to upper "
          << hi - value << "; ";
    }
    if (multiplier < -mscale && (!std::isfinite(lo) || -multiplier * (value - lo) > mscale)) {
      why << what << " " << i << " multiplier " << multiplier << " but distance to lower "
          << value - lo << "; ";
    }
  };
  for (int i = 0; i < qp.num_constraints(); ++i) {
    check("row", i, ax(i), qp.lower(i), qp.upper(i), y(i));
  }
  for (int j = 0; j < qp.num_variables(); ++j) {
    check("bound", j, x(j), qp.x_lower(j), qp.x_upper(j), z(j));
  }
  if (why.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << why.str();
}

/// Checks the Farkas certificate documented on QpResult: Aᵀy + z = 0 and a
/// negative support value, with only finite sides weighted.
inline ::testing::AssertionResult IsInfeasibilityCertificate(const DenseQp& qp,
                                                             const QpResult& result) {
  const Eigen::VectorXd& y = result.row_multipliers;
  const Eigen::VectorXd& z = result.bound_multipliers;
  double support = 0.0;
  double weight = 0.0;
  std::ostringstream why;
  const auto add = [&](double multiplier, double lo, double hi, double normal_norm) {
    if (multiplier > 0.0) {
      if (!std::isfinite(hi)) why << "positive weight on an infinite upper side; ";
      support += multiplier * hi;
    } else if (multiplier < 0.0) {
      if (!std::isfinite(lo)) why << "negative weight on an infinite lower side; ";
      support += multiplier * lo;
    }
    weight += std::abs(multiplier) * (1.0 + normal_norm);
  };
  for (int i = 0; i < qp.num_constraints(); ++i) {
    add(y(i), qp.lower(i), qp.upper(i), qp.A.row(i).lpNorm<Eigen::Infinity>());
  }
  for (int j = 0; j < qp.num_variables(); ++j) add(z(j), qp.x_lower(j), qp.x_upper(j), 1.0);
  const double residual = (qp.A.transpose() * y + z).lpNorm<Eigen::Infinity>();
  if (!(weight > 0.0)) why << "the certificate is zero; ";
  if (residual > 1e-9 * weight) why << "residual |Aᵀy + z| = " << residual << "; ";
  if (!(support < -1e-9 * weight)) why << "support " << support << " is not negative; ";
  if (why.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << why.str();
}

}  // namespace hmpc::mpc::testing_qp
