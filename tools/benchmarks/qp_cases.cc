#include "hmpc/tools/benchmarks/qp_cases.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::tools {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Moves the upper bound of the first variable inactive at the optimum below its
// optimal value, so the warm re-solve has real work to do.
mpc::DenseQp ChangeOneBound(const mpc::DenseQp& qp) {
  mpc::DenseQpSolver solver(qp.num_variables(), qp.num_constraints());
  mpc::QpResult result;
  mpc::DenseQp changed = qp;
  if (solver.Solve(qp, {}, &result) != mpc::QpStatus::kSolved) return changed;
  for (int j = 0; j < qp.num_variables(); ++j) {
    if (result.working_set.bounds[j] != mpc::ActiveSide::kInactive) continue;
    // A small move: the MPC QPs are so sensitive (cond(H) ~ 1e9 at horizon 10) that a
    // large one makes them infeasible.
    const double span = std::isfinite(qp.x_lower(j)) ? result.x(j) - qp.x_lower(j) : 1.0;
    changed.x_upper(j) = result.x(j) - std::min(0.5 * span, 0.1 * (1.0 + std::abs(result.x(j))));
    return changed;
  }
  return changed;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

mpc::DenseQp MakeMpcQp(int horizon) {
  HMPC_THROW_UNLESS(horizon > 0, "horizon = " + std::to_string(horizon));
  const mpc::DiscreteModel model = mpc::Discretize(mpc::BuiltinModel("r50"), 1.0);
  const int nx = model.num_states();
  const int nu = model.num_inputs();
  const int N = horizon;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx);
  const double start[] = {5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001};
  for (int i = 0; i < std::min(nx, 8); ++i) x0(i) = start[i];
  Eigen::VectorXd x_f = Eigen::VectorXd::Zero(nx);
  x_f.head(3).setConstant(80.0);
  // Prediction X = Sx x0 + Su U for k = 1..N.
  Eigen::MatrixXd Sx(nx * N, nx);
  Eigen::MatrixXd Su = Eigen::MatrixXd::Zero(nx * N, nu * N);
  Eigen::MatrixXd power = model.Ad;
  for (int k = 0; k < N; ++k) {
    Sx.middleRows(nx * k, nx) = power;
    power = model.Ad * power;
    for (int i = 0; i <= k; ++i) {
      Su.block(nx * k, nu * i, nx, nu) =
          k == i ? model.Bd : Eigen::MatrixXd(model.Ad * Su.block(nx * (k - 1), nu * i, nx, nu));
    }
  }
  const Eigen::VectorXd free_response = Sx * x0 - x_f.replicate(N, 1);
  mpc::DenseQp qp;
  const int n = nu * N;
  qp.H = 2.0 * (Su.transpose() * Su + Eigen::MatrixXd::Identity(n, n));
  qp.f = 2.0 * Su.transpose() * free_response;
  qp.x_lower = Eigen::VectorXd::Constant(n, -30.0);
  qp.x_upper = Eigen::VectorXd::Constant(n, 30.0);
  // Rows per step: p_x, p_y, p_z in [-200, 300]; x <= 40; y - x <= 15; z >= 2.
  const int rows_per_step = 6;
  qp.A.resize(rows_per_step * N, n);
  qp.lower.resize(rows_per_step * N);
  qp.upper.resize(rows_per_step * N);
  Eigen::MatrixXd G(rows_per_step, 3);
  G << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, -1, 1, 0, 0, 0, 1;
  Eigen::VectorXd lo(rows_per_step), hi(rows_per_step);
  lo << -200, -200, -200, -kInf, -kInf, 2;
  hi << 300, 300, 300, 40, 15, kInf;
  for (int k = 0; k < N; ++k) {
    const Eigen::MatrixXd GC = G * model.C;
    const Eigen::VectorXd offset = GC * (Sx.middleRows(nx * k, nx) * x0);
    qp.A.middleRows(rows_per_step * k, rows_per_step) = GC * Su.middleRows(nx * k, nx);
    qp.lower.segment(rows_per_step * k, rows_per_step) = lo - offset;
    qp.upper.segment(rows_per_step * k, rows_per_step) = hi - offset;
  }
  return qp;
}

mpc::DenseQp MakeRandomQp(int n, int m, unsigned seed) {
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto random = [&](int rows, int cols) {
    Eigen::MatrixXd out(rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) out(i, j) = uniform(engine);
    }
    return out;
  };
  mpc::DenseQp qp;
  const Eigen::MatrixXd B = random(n, n);
  qp.H = B * B.transpose() + Eigen::MatrixXd::Identity(n, n);
  qp.f = 10.0 * random(n, 1);
  qp.A = random(m, n);
  const Eigen::VectorXd center = 0.5 * random(n, 1);
  const Eigen::VectorXd ac = qp.A * center;
  qp.lower = ac - Eigen::VectorXd::Constant(m, 0.5);
  qp.upper = ac + Eigen::VectorXd::Constant(m, 0.5);
  qp.x_lower = Eigen::VectorXd::Constant(n, -1.0);
  qp.x_upper = Eigen::VectorXd::Constant(n, 1.0);
  return qp;
}

std::vector<QpBenchmarkCase> MakeQpBenchmarkCases() {
  std::vector<QpBenchmarkCase> cases;
  for (int horizon : {4, 10, 20}) {
    QpBenchmarkCase mpc_case;
    mpc_case.name = "mpc_h" + std::to_string(horizon);
    mpc_case.qp = MakeMpcQp(horizon);
    mpc_case.changed = ChangeOneBound(mpc_case.qp);
    QpBenchmarkCase random_case;
    random_case.name = "random_h" + std::to_string(horizon);
    random_case.qp = MakeRandomQp(mpc_case.qp.num_variables(), mpc_case.qp.num_constraints(),
                                  static_cast<unsigned>(horizon));
    random_case.changed = ChangeOneBound(random_case.qp);
    cases.push_back(std::move(mpc_case));
    cases.push_back(std::move(random_case));
  }
  return cases;
}

QpCaseTiming TimeQpCase(const QpBenchmarkCase& c, int repeats) {
  HMPC_THROW_UNLESS(repeats > 0, "repeats = " + std::to_string(repeats));
  using Clock = std::chrono::steady_clock;
  const auto micros = [](Clock::duration d) {
    return std::chrono::duration<double, std::micro>(d).count();
  };
  const int n = c.qp.num_variables();
  const int m = c.qp.num_constraints();
  mpc::DenseQpSolver solver(n, m);
  mpc::QpResult parent, result;
  // A problem with another H, solved in between to force a fresh factorization.
  mpc::DenseQp other = c.qp;
  other.H.diagonal().array() += 1.0;
  std::vector<double> cold, cold_cached, warm, warm_rebuild;
  QpCaseTiming out;
  out.name = c.name;
  out.variables = n;
  out.rows = m;
  for (int r = 0; r < repeats; ++r) {
    solver.Solve(other, {}, &result);
    auto t0 = Clock::now();
    solver.Solve(c.qp, {}, &parent);
    cold.push_back(micros(Clock::now() - t0));
    t0 = Clock::now();
    solver.Solve(c.qp, {}, &parent);
    cold_cached.push_back(micros(Clock::now() - t0));
    t0 = Clock::now();
    solver.Solve(c.changed, parent.working_set, &result);
    warm.push_back(micros(Clock::now() - t0));
    out.warm_iterations = result.info.iterations;
    out.warm_status = std::string(mpc::ToString(result.status));
    solver.Solve(c.changed, {}, &result);  // same H, another final working set
    t0 = Clock::now();
    solver.Solve(c.changed, parent.working_set, &result);
    warm_rebuild.push_back(micros(Clock::now() - t0));
  }
  out.cold_iterations = parent.info.iterations;
  out.cold_status = std::string(mpc::ToString(parent.status));
  out.cold_median_us = Median(cold);
  out.cold_cached_median_us = Median(cold_cached);
  out.warm_median_us = Median(warm);
  out.warm_rebuild_median_us = Median(warm_rebuild);
  return out;
}

}  // namespace hmpc::tools
