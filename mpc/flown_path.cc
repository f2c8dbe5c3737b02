#include "hmpc/mpc/flown_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Exact Taylor terms of (1) in SecondDerivativeBound(); the tail goes through ‖A‖∞.
constexpr int kTaylorOrder = 12;

// MaximumOverSample(): first pieces, and the shortest piece that is split.
constexpr int kFirstPieces = 64;
constexpr double kShortestPiece_s = 1e-9;

// ComputePathMargins(): sub-cells per grid cell for the bound on |ẍ| between
// grid points, and the largest ‖z‖∞ (scaled) that still counts as bounded.
constexpr int kSubCells = 8;
constexpr int kSubCellOrder = 6;
constexpr double kUnbounded = 1e4;

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

double InfinityNorm(const Eigen::MatrixXd& M) {
  return M.rows() == 0 ? 0.0 : M.cwiseAbs().rowwise().sum().maxCoeff();
}

// Σ_{k>K} a^k / k!, a ≥ 0, without the cancellation of e^a − Σ_{k≤K}.
double ExponentialTail(double a, int K) {
  double term = 1.0;
  for (int k = 1; k <= K; ++k) term *= a / k;
  double sum = 0.0;
  for (int k = K + 1;; ++k) {
    term *= a / k;
    sum += term;
    // Once a/(k+1) ≤ 1/2 the rest is at most the last term.
    if (a / (k + 1) <= 0.5 && term <= 1e-17 * std::max(sum, 1e-300)) return sum + term;
    if (!std::isfinite(sum)) return kInf;
  }
}

// max c·z over P = {lo ≤ G z ≤ hi, zl ≤ z ≤ zu}, certified by weak duality
// (flown_path.h, "Margins"). The QP runs on scaled variables z = D z̃ with
// D_j the larger magnitude of z_j's finite bounds (1 without), so that one ε
// suits every coordinate.
class CertifiedMaximizer {
 public:
  CertifiedMaximizer(const Eigen::MatrixXd& G, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                     const Eigen::VectorXd& zl, const Eigen::VectorXd& zu, double epsilon)
      : n_(static_cast<int>(zl.size())),
        solver_(static_cast<int>(zl.size()), static_cast<int>(G.rows())) {
    scale_ = Eigen::VectorXd::Ones(n_);
    for (int j = 0; j < n_; ++j) {
      double s = 0.0;
      if (std::isfinite(zl[j])) s = std::max(s, std::abs(zl[j]));
      if (std::isfinite(zu[j])) s = std::max(s, std::abs(zu[j]));
      if (s > 0.0) scale_[j] = s;
    }
    qp_.H = epsilon * Eigen::MatrixXd::Identity(n_, n_);
    qp_.f = Eigen::VectorXd::Zero(n_);
    qp_.A = G * scale_.asDiagonal();
    qp_.lower = lo;
    qp_.upper = hi;
    qp_.x_lower = zl.cwiseQuotient(scale_);
    qp_.x_upper = zu.cwiseQuotient(scale_);
    coordinate_bound_ = Eigen::VectorXd::Constant(n_, kInf);
  }

  // Bounds every coordinate; false if P is empty.
  // @throws std::invalid_argument if P is unbounded in some coordinate (named by `names`).
  bool Prepare(const std::vector<std::string>& names) {
    double largest = 0.0, residual = 0.0;
    Eigen::VectorXd up(n_), down(n_), up_residual(n_), down_residual(n_);
    for (int j = 0; j < n_; ++j) {
      for (const double sign : {1.0, -1.0}) {
        Eigen::VectorXd c = Eigen::VectorXd::Zero(n_);
        c[j] = sign;
        const Certificate certificate = Solve(c);
        if (certificate.empty) return false;
        (sign > 0 ? up : down)[j] = certificate.value;
        (sign > 0 ? up_residual : down_residual)[j] = certificate.residual;
        largest = std::max(largest, std::abs(certificate.value));
        residual = std::max(residual, certificate.residual);
      }
    }
    // A residual near 1 means the QP's regularization, not a row, stopped some
    // coordinate: the polytope is unbounded there (as far as ε can tell).
    norm_bound_ = residual < 0.5 ? largest / (1.0 - residual) : kInf;
    if (!(norm_bound_ < kUnbounded)) {
      int worst = 0;
      for (int j = 0; j < n_; ++j) {
        if (std::max(up[j], down[j]) > std::max(up[worst], down[worst])) worst = j;
      }
      throw std::invalid_argument(
          "the flown path between the points is unbounded: " + names[static_cast<size_t>(worst)] +
          " can grow without limit within the rows (to " +
          Number(std::max(up[worst], down[worst]) * scale_[worst]) +
          " and beyond); limit the states the dynamics need (the velocities, attitudes and "
          "rates)");
    }
    for (int j = 0; j < n_; ++j) {
      const double scaled =
          std::max(up[j] + up_residual[j] * norm_bound_, down[j] + down_residual[j] * norm_bound_);
      coordinate_bound_[j] = scaled * scale_[j];
    }
    return true;
  }

  // A certified upper bound on max c·z over P (after Prepare()).
  double Maximize(const Eigen::VectorXd& c) {
    const Certificate certificate = Solve(c.cwiseProduct(scale_));
    return certificate.value + certificate.residual * norm_bound_;
  }

  // |z_j| ≤ coordinate_bound()[j] on P (after Prepare()).
  [[nodiscard]] const Eigen::VectorXd& coordinate_bound() const { return coordinate_bound_; }

 private:
  struct Certificate {
    double value = kInf;     // the multipliers' bound without the residual term
    double residual = kInf;  // ‖r‖₁ in scaled variables, times the normalization
    bool empty = false;      // P has no point
  };

  // Certificate for max c̃·z̃ over the scaled polytope.
  Certificate Solve(const Eigen::VectorXd& c_scaled) {
    Certificate out;
    const double norm = c_scaled.cwiseAbs().maxCoeff();
    if (norm == 0.0) return Certificate{0.0, 0.0, false};
    qp_.f = -c_scaled / norm;
    QpSolveOptions options;
    options.matrices_unchanged = solved_once_;
    QpStatus status = solver_.Solve(qp_, warm_, options, &result_);
    if (status != QpStatus::kSolved && status != QpStatus::kInfeasible) {
      status = solver_.Solve(qp_, WorkingSet{}, &result_);  // a cold retry
    }
    if (status == QpStatus::kInfeasible) {
      out.empty = true;
      return out;
    }
    if (status != QpStatus::kSolved) return out;  // no certificate: +∞
    solved_once_ = true;
    warm_ = result_.working_set;
    const Eigen::VectorXd& y = result_.row_multipliers;
    Eigen::VectorXd w = result_.bound_multipliers;
    double value = 0.0;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      if (y[i] > 0.0) value += y[i] * qp_.upper[i];
      if (y[i] < 0.0) value += y[i] * qp_.lower[i];
    }
    for (int j = 0; j < n_; ++j) {
      const double side = w[j] > 0.0 ? qp_.x_upper[j] : qp_.x_lower[j];
      if (w[j] != 0.0 && !std::isfinite(side)) {
        w[j] = 0.0;  // goes into the residual instead
      } else if (w[j] != 0.0) {
        value += w[j] * side;
      }
    }
    if (!std::isfinite(value)) return out;
    const Eigen::VectorXd r = c_scaled / norm - qp_.A.transpose() * y - w;
    out.value = norm * value;
    out.residual = norm * r.cwiseAbs().sum();
    return out;
  }

  int n_;
  Eigen::VectorXd scale_;
  DenseQp qp_;
  DenseQpSolver solver_;
  QpResult result_;
  WorkingSet warm_;
  bool solved_once_ = false;

  double norm_bound_ = kInf;
  Eigen::VectorXd coordinate_bound_;
};

}  // namespace

SampleFlow::SampleFlow(Eigen::MatrixXd Ac, Eigen::MatrixXd Bc, double Ts)
    : A_(std::move(Ac)), B_(std::move(Bc)), Ts_(Ts) {
  HMPC_THROW_UNLESS(
      A_.rows() == A_.cols() && A_.rows() >= 1 && B_.rows() == A_.rows() && B_.cols() >= 1,
      "A is " + std::to_string(A_.rows()) + "x" + std::to_string(A_.cols()) + " and B " +
          std::to_string(B_.rows()) + "x" + std::to_string(B_.cols()) +
          "; expected nx x nx and nx x nu");
  HMPC_THROW_UNLESS(A_.allFinite() && B_.allFinite(), "A and B must be finite");
  HMPC_THROW_UNLESS(std::isfinite(Ts_) && Ts_ > 0.0, "Ts = " + Number(Ts_) + "; must be > 0");
  norm_A_ = InfinityNorm(A_);
}

void SampleFlow::Transition(double tau, Eigen::MatrixXd* Phi, Eigen::MatrixXd* Gamma) const {
  HMPC_THROW_UNLESS(std::isfinite(tau) && tau >= 0.0, "tau = " + Number(tau) + "; must be >= 0");
  HMPC_THROW_UNLESS(Phi != nullptr && Gamma != nullptr, "Phi and Gamma must not be null");
  const Eigen::Index nx = A_.rows(), nu = B_.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nx + nu, nx + nu);
  M.topLeftCorner(nx, nx) = A_ * tau;
  M.topRightCorner(nx, nu) = B_ * tau;
  const Eigen::MatrixXd E = M.exp();
  *Phi = E.topLeftCorner(nx, nx);
  *Gamma = E.topRightCorner(nx, nu);
}

Eigen::VectorXd SampleFlow::State(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                  double tau) const {
  HMPC_THROW_UNLESS(x.size() == A_.rows() && u.size() == B_.cols(),
                    "x has " + std::to_string(x.size()) + " and u " + std::to_string(u.size()) +
                        " entries; expected nx and nu");
  Eigen::MatrixXd Phi, Gamma;
  Transition(tau, &Phi, &Gamma);
  return Phi * x + Gamma * u;
}

PathPointMaps SampleFlow::PointMaps(int points) const {
  HMPC_THROW_UNLESS(points >= 1, "points = " + std::to_string(points) + "; must be >= 1");
  PathPointMaps maps;
  maps.points = points;
  for (int i = 1; i <= points; ++i) {
    Eigen::MatrixXd Phi, Gamma;
    Transition(Ts_ * i / points, &Phi, &Gamma);
    maps.Phi.push_back(std::move(Phi));
    maps.Gamma.push_back(std::move(Gamma));
  }
  return maps;
}

Eigen::VectorXd SampleFlow::SecondDerivativeBound(const Eigen::VectorXd& x,
                                                  const Eigen::VectorXd& u, double width) const {
  HMPC_THROW_UNLESS(x.size() == A_.rows() && u.size() == B_.cols(),
                    "x and u must have nx and nu entries");
  HMPC_THROW_UNLESS(std::isfinite(width) && width >= 0.0,
                    "width = " + Number(width) + "; must be >= 0");
  // ẍ(τ + σ) = Σ_k σ^k A^k v / k!, v = ẍ(τ) = A (A x + B u).
  Eigen::VectorXd term = A_ * (A_ * x + B_ * u);
  const double norm_v = term.cwiseAbs().maxCoeff();
  Eigen::VectorXd bound = term.cwiseAbs();
  double factor = 1.0;
  for (int k = 1; k <= kTaylorOrder; ++k) {
    term = A_ * term;
    factor *= width / k;
    bound += factor * term.cwiseAbs();
  }
  bound.array() += ExponentialTail(norm_A_ * width, kTaylorOrder) * norm_v;
  return bound;
}

std::vector<SampleMaximum> MaximaOverSample(const SampleFlow& flow, const Eigen::VectorXd& x,
                                            const Eigen::VectorXd& u,
                                            const std::vector<int>& states,
                                            const std::vector<double>& tolerances) {
  HMPC_THROW_UNLESS(x.size() == flow.num_states() && u.size() == flow.num_inputs(),
                    "x and u must have nx and nu entries");
  HMPC_THROW_UNLESS(states.size() == tolerances.size(),
                    "states and tolerances must have as many entries");
  for (std::size_t k = 0; k < states.size(); ++k) {
    HMPC_THROW_UNLESS(0 <= states[k] && states[k] < flow.num_states(),
                      "state " + std::to_string(states[k]) + " is out of range");
    HMPC_THROW_UNLESS(std::isfinite(tolerances[k]) && tolerances[k] > 0.0,
                      "tolerance = " + Number(tolerances[k]) + "; must be > 0");
  }
  const std::size_t count = states.size();
  // One piece, with (2) of the file comment for every state at once.
  struct Piece {
    double a, width;
    Eigen::VectorXd xa, xb;
    std::vector<double> bound;  // per state
  };
  std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> step;  // Φ, Γ by depth
  const auto step_of = [&](int depth) -> const std::pair<Eigen::MatrixXd, Eigen::MatrixXd>& {
    while (static_cast<int>(step.size()) <= depth) {
      Eigen::MatrixXd Phi, Gamma;
      flow.Transition(flow.Ts() / kFirstPieces / std::pow(2.0, static_cast<double>(step.size())),
                      &Phi, &Gamma);
      step.emplace_back(std::move(Phi), std::move(Gamma));
    }
    return step[static_cast<size_t>(depth)];
  };
  std::vector<SampleMaximum> best(count);
  for (std::size_t k = 0; k < count; ++k) best[k].value = std::abs(x[states[k]]);
  const auto attain = [&](const Eigen::VectorXd& state, double tau) {
    for (std::size_t k = 0; k < count; ++k) {
      if (std::abs(state[states[k]]) > best[k].value) {
        best[k].value = std::abs(state[states[k]]);
        best[k].tau = tau;
      }
    }
  };
  const auto make = [&](double a, double width, Eigen::VectorXd xa, Eigen::VectorXd xb) {
    const Eigen::VectorXd curvature = flow.SecondDerivativeBound(xa, u, width);
    Piece piece{a, width, std::move(xa), std::move(xb), std::vector<double>(count)};
    for (std::size_t k = 0; k < count; ++k) {
      const int s = states[k];
      piece.bound[k] = std::max(std::abs(piece.xa[s]), std::abs(piece.xb[s])) +
                       width * width / 8.0 * curvature[s];
    }
    return piece;
  };
  // A piece is open while some state's bound on it is beyond that state's
  // attained maximum by more than its tolerance.
  const auto open = [&](const Piece& piece) {
    for (std::size_t k = 0; k < count; ++k) {
      if (piece.bound[k] > best[k].value + tolerances[k]) return true;
    }
    return false;
  };
  std::vector<Piece> pending;
  Eigen::VectorXd xa = x;
  const double width = flow.Ts() / kFirstPieces;
  for (int i = 0; i < kFirstPieces; ++i) {
    const auto& [Phi, Gamma] = step_of(0);
    Eigen::VectorXd xb = Phi * xa + Gamma * u;
    attain(xb, (i + 1) * width);
    pending.push_back(make(i * width, width, xa, xb));
    xa = std::move(xb);
  }
  std::vector<double> proven(count);
  for (std::size_t k = 0; k < count; ++k) proven[k] = best[k].value;
  // Split the open pieces until none is left (depth-first; the attained maxima
  // only grow, so a piece closed once stays closed).
  while (!pending.empty()) {
    Piece piece = std::move(pending.back());
    pending.pop_back();
    if (!open(piece) || piece.width / 2.0 < kShortestPiece_s) {
      for (std::size_t k = 0; k < count; ++k) proven[k] = std::max(proven[k], piece.bound[k]);
      continue;
    }
    const int depth = static_cast<int>(std::lround(std::log2(width / piece.width))) + 1;
    const auto& [Phi, Gamma] = step_of(depth);
    Eigen::VectorXd middle = Phi * piece.xa + Gamma * u;
    attain(middle, piece.a + piece.width / 2.0);
    pending.push_back(make(piece.a, piece.width / 2.0, piece.xa, middle));
    pending.push_back(make(piece.a + piece.width / 2.0, piece.width / 2.0, std::move(middle),
                           std::move(piece.xb)));
  }
  for (std::size_t k = 0; k < count; ++k) {
    // A piece closed early may have been closed against a smaller attained
    // value; its bound still holds, and is within the tolerance of the final one.
    best[k].bound = std::max(proven[k], best[k].value);
  }
  return best;
}

SampleMaximum MaximumOverSample(const SampleFlow& flow, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& u, int s, double tolerance) {
  return MaximaOverSample(flow, x, u, {s}, {tolerance}).front();
}

namespace {

// The variables z of ComputePathMargins()'s programs and what they give:
// z = (x_{k−1} on `carried`, u_{k−1}, u_k) after a constrained sample, or z = u_0
// from a known start; the current sample starts at x_k = M z + m with input
// u_k = U z, the previous one (if any) at M_previous z with U_previous z.
struct MarginVariables {
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;  // z's box
  Eigen::MatrixXd M, U, M_previous, U_previous;
  Eigen::VectorXd m;
  bool known_start = false;
};

MarginVariables MakeMarginVariables(const SampleFlow& flow, const Eigen::VectorXd& u_lower,
                                    const Eigen::VectorXd& u_upper, const StateLimits& limits,
                                    const std::vector<std::string>& state_names,
                                    const Eigen::VectorXd* x_first) {
  const int nx = flow.num_states(), nu = flow.num_inputs();
  const Eigen::MatrixXd& A = flow.A();
  MarginVariables z;
  z.known_start = x_first != nullptr;
  std::vector<int> carried;
  if (!z.known_start) {
    for (int i = 0; i < nx; ++i) {
      if (A.col(i).cwiseAbs().maxCoeff() > 0.0 || limits.IsLimited(i)) {
        carried.push_back(i);
        const std::string name = static_cast<int>(state_names.size()) == nx
                                     ? "'" + state_names[static_cast<size_t>(i)] + "'"
                                     : std::to_string(i);
        z.names.push_back("state " + name + " (at the previous sample's start)");
      }
    }
    for (int i = 0; i < nu; ++i) z.names.push_back("input " + std::to_string(i) + " (previous)");
  }
  for (int i = 0; i < nu; ++i) z.names.push_back("input " + std::to_string(i));
  const int nc = static_cast<int>(carried.size());
  const int nz = z.known_start ? nu : nc + 2 * nu;
  const int u_current = z.known_start ? 0 : nc + nu;
  z.lower.resize(nz);
  z.upper.resize(nz);
  for (int a = 0; a < nc; ++a) {
    const double L = limits.IsLimited(carried[a]) ? limits.bound[carried[a]] : kInf;
    z.lower[a] = -L;
    z.upper[a] = L;
  }
  if (!z.known_start) {
    z.lower.segment(nc, nu) = u_lower;
    z.upper.segment(nc, nu) = u_upper;
  }
  z.lower.segment(u_current, nu) = u_lower;
  z.upper.segment(u_current, nu) = u_upper;

  z.U = Eigen::MatrixXd::Zero(nu, nz);
  z.U.middleCols(u_current, nu).setIdentity();
  z.M = Eigen::MatrixXd::Zero(nx, nz);
  z.m = Eigen::VectorXd::Zero(nx);
  z.M_previous = Eigen::MatrixXd::Zero(nx, nz);
  if (z.known_start) {
    z.m = *x_first;
  } else {
    for (int a = 0; a < nc; ++a) z.M_previous(carried[a], a) = 1.0;
    z.U_previous = Eigen::MatrixXd::Zero(nu, nz);
    z.U_previous.middleCols(nc, nu).setIdentity();
    Eigen::MatrixXd Phi, Gamma;
    flow.Transition(flow.Ts(), &Phi, &Gamma);
    z.M = Phi * z.M_previous + Gamma * z.U_previous;
  }
  return z;
}

// The programs' rows: the limits at the q points of the sample (and of the
// previous one), lo ≤ G z ≤ hi.
void LimitRows(const SampleFlow& flow, int q, const MarginVariables& z, const StateLimits& limits,
               const std::vector<int>& limited, Eigen::MatrixXd* G, Eigen::VectorXd* lo,
               Eigen::VectorXd* hi) {
  const int nx = flow.num_states();
  const double h = flow.Ts() / q;
  const int samples = z.known_start ? 1 : 2;
  const int num_rows = samples * q * static_cast<int>(limited.size());
  G->resize(num_rows, z.lower.size());
  lo->resize(num_rows);
  hi->resize(num_rows);
  Eigen::MatrixXd Phi, Gamma;
  int row = 0;
  for (int sample = 0; sample < samples; ++sample) {
    const bool previous = !z.known_start && sample == 0;
    const Eigen::MatrixXd& start = previous ? z.M_previous : z.M;
    const Eigen::MatrixXd& input = previous ? z.U_previous : z.U;
    const Eigen::VectorXd start_offset = previous ? Eigen::VectorXd::Zero(nx) : z.m;
    for (int i = 1; i <= q; ++i) {
      flow.Transition(h * i, &Phi, &Gamma);
      const Eigen::MatrixXd X = Phi * start + Gamma * input;
      const Eigen::VectorXd x0 = Phi * start_offset;
      for (const int s : limited) {
        G->row(row) = X.row(s);
        (*lo)[row] = -limits.bound[s] - x0[s];
        (*hi)[row] = limits.bound[s] - x0[s];
        ++row;
      }
    }
  }
}

// The largest deviation of each target state from the polyline through the q
// points, at the grid's interior times (settings.grid per piece), over the
// maximizer's polytope: into margins->state.
void GridDeviations(const SampleFlow& flow, int q, int cells, const MarginVariables& z,
                    const std::vector<int>& targets, bool symmetric, CertifiedMaximizer* maximizer,
                    PathMargins* margins) {
  const double h = flow.Ts() / q;
  const int grid_points = q * cells + 1;
  std::vector<Eigen::MatrixXd> X(static_cast<size_t>(grid_points));
  std::vector<Eigen::VectorXd> X0(static_cast<size_t>(grid_points));
  Eigen::MatrixXd Phi, Gamma;
  for (int g = 0; g < grid_points; ++g) {
    flow.Transition(h * g / cells, &Phi, &Gamma);
    X[static_cast<size_t>(g)] = Phi * z.M + Gamma * z.U;
    X0[static_cast<size_t>(g)] = Phi * z.m;
  }
  for (const int s : targets) {
    double worst = 0.0;
    for (int piece = 0; piece < q; ++piece) {
      const int first = piece * cells, last = first + cells;
      for (int j = 1; j < cells; ++j) {
        const double f = static_cast<double>(j) / cells;
        const int g = first + j;
        const Eigen::VectorXd c =
            (X[static_cast<size_t>(g)].row(s) - (1.0 - f) * X[static_cast<size_t>(first)].row(s) -
             f * X[static_cast<size_t>(last)].row(s))
                .transpose();
        const double c0 = X0[static_cast<size_t>(g)][s] -
                          (1.0 - f) * X0[static_cast<size_t>(first)][s] -
                          f * X0[static_cast<size_t>(last)][s];
        worst = std::max(worst, maximizer->Maximize(c) + c0);
        // −P = P (after a constrained sample, with a symmetric input box): max of −c·z is max of
        // c·z.
        worst =
            std::max(worst, symmetric ? maximizer->Maximize(c) - c0 : maximizer->Maximize(-c) - c0);
      }
    }
    margins->state[s] = worst;
  }
}

// sup |ẍ_s| over the sample, per state, for the bound between grid points δ
// apart (file comment). On a sub-cell [τ_f, τ_f + δ'] of width δ' = δ/kSubCells,
// (1) gives ẍ(τ_f + σ) = Σ_k σ^k A^k ẍ(τ_f) / k!, with ẍ(τ_f) = A Φ(τ_f) (A x_k +
// B u_k) = K z + k0 affine in z: the terms up to kSubCellOrder are bounded with
// the coordinate bounds zb of z, the tail through ‖A‖∞.
Eigen::VectorXd SecondDerivativeSup(const SampleFlow& flow, int q, int cells,
                                    const MarginVariables& z, const Eigen::VectorXd& zb) {
  const int nx = flow.num_states();
  const Eigen::MatrixXd& A = flow.A();
  const Eigen::MatrixXd velocity_map = A * z.M + flow.B() * z.U;
  const Eigen::VectorXd velocity_offset = A * z.m;
  const double delta = flow.Ts() / q / cells;
  const double sub_width = delta / kSubCells;
  Eigen::MatrixXd sub_Phi, sub_Gamma, Phi, Gamma;
  flow.Transition(sub_width, &sub_Phi, &sub_Gamma);
  const double tail = ExponentialTail(InfinityNorm(A) * sub_width, kSubCellOrder);
  Eigen::VectorXd sup = Eigen::VectorXd::Zero(nx);
  for (int g = 0; g + 1 < q * cells + 1; ++g) {
    flow.Transition(flow.Ts() / q * g / cells, &Phi, &Gamma);  // as GridDeviations()
    Eigen::MatrixXd P = Phi;
    for (int sub = 0; sub < kSubCells; ++sub) {
      Eigen::MatrixXd K = A * P * velocity_map;
      Eigen::VectorXd k0 = A * P * velocity_offset;
      const Eigen::VectorXd b0 = K.cwiseAbs() * zb + k0.cwiseAbs();
      Eigen::VectorXd b = b0;
      double factor = 1.0;
      for (int k = 1; k <= kSubCellOrder; ++k) {
        K = A * K;
        k0 = A * k0;
        factor *= sub_width / k;
        b += factor * (K.cwiseAbs() * zb + k0.cwiseAbs());
      }
      sup = sup.cwiseMax(b + Eigen::VectorXd::Constant(nx, tail * b0.maxCoeff()));
      P = sub_Phi * P;
    }
  }
  return sup;
}

}  // namespace

PathMargins ComputePathMargins(const SampleFlow& flow, int points, const Eigen::VectorXd& u_lower,
                               const Eigen::VectorXd& u_upper, const StateLimits& limits,
                               const std::array<int, 3>& positions,
                               const std::vector<std::string>& state_names,
                               const Eigen::VectorXd* x_first, const PathMarginSettings& settings) {
  const int nx = flow.num_states(), nu = flow.num_inputs();
  HMPC_THROW_UNLESS(points >= 1, "points = " + std::to_string(points) + "; must be >= 1");
  HMPC_THROW_UNLESS(settings.grid >= 1, "PathMarginSettings::grid = " +
                                            std::to_string(settings.grid) + "; must be >= 1");
  HMPC_THROW_UNLESS(settings.regularization > 0.0 && settings.regularization <= 1e-2,
                    "PathMarginSettings::regularization = " + Number(settings.regularization) +
                        "; must be in (0, 1e-2]");
  HMPC_THROW_UNLESS(u_lower.size() == nu && u_upper.size() == nu && u_lower.allFinite() &&
                        u_upper.allFinite() && (u_lower.array() <= u_upper.array()).all(),
                    "input bounds must be finite intervals with nu entries");
  HMPC_THROW_UNLESS(limits.bound.size() == 0 || limits.bound.size() == nx,
                    "limits have " + std::to_string(limits.bound.size()) +
                        " entries; expected 0 or nx = " + std::to_string(nx));
  for (const int p : positions) {
    HMPC_THROW_UNLESS(0 <= p && p < nx, "position state " + std::to_string(p) + " is out of range");
  }
  HMPC_THROW_UNLESS(x_first == nullptr || (x_first->size() == nx && x_first->allFinite()),
                    "x_first must be finite with nx entries");

  const MarginVariables z =
      MakeMarginVariables(flow, u_lower, u_upper, limits, state_names, x_first);
  std::vector<int> limited;
  for (int i = 0; i < nx; ++i) {
    if (limits.IsLimited(i)) limited.push_back(i);
  }
  Eigen::MatrixXd G;
  Eigen::VectorXd lo, hi;
  LimitRows(flow, points, z, limits, limited, &G, &lo, &hi);
  CertifiedMaximizer maximizer(G, lo, hi, z.lower, z.upper, settings.regularization);
  PathMargins margins;
  margins.state = Eigen::VectorXd::Zero(nx);
  if (!maximizer.Prepare(z.names)) {
    margins.feasible = false;
    return margins;
  }

  // The polytope is symmetric (z ∈ P ⇔ −z ∈ P) when its rows and bounds are,
  // which halves the programs; with a known start the offsets break it.
  const bool symmetric = !z.known_start && (u_lower + u_upper).cwiseAbs().maxCoeff() == 0.0;
  // Targets: the limited states and the positions.
  std::vector<int> targets = limited;
  for (const int p : positions) {
    if (std::find(targets.begin(), targets.end(), p) == targets.end()) targets.push_back(p);
  }
  const int cells = settings.grid + 1;  // per piece
  GridDeviations(flow, points, cells, z, targets, symmetric, &maximizer, &margins);
  // Between grid points δ apart: + δ²/8 · sup |ẍ_s| (file comment).
  const Eigen::VectorXd sup =
      SecondDerivativeSup(flow, points, cells, z, maximizer.coordinate_bound());
  const double delta = flow.Ts() / points / cells;
  for (const int s : targets) {
    margins.state[s] += delta * delta / 8.0 * sup[s];
    HMPC_THROW_UNLESS(std::isfinite(margins.state[s]),
                      "the flown path's margin of state " + std::to_string(s) +
                          " is not finite (the certificate failed)");
  }
  return margins;
}

}  // namespace hmpc::mpc
