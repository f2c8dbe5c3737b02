#include "tests/test_utilities/flown_replay.h"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

namespace hmpc::test {
namespace {

// Signed distance to a closed box, written out again (not geometry::SignedDistance).
double DistanceToBox(const Eigen::Vector3d& p, const geometry::Box& box) {
  double outside = 0.0;
  double inside = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double below = box.min_W[i] - p[i];
    const double above = p[i] - box.max_W[i];
    const double beyond = std::max(below, above);  // > 0 outside this slab
    if (beyond > 0.0) outside += beyond * beyond;
    inside = std::max(inside, beyond);
  }
  return outside > 0.0 ? std::sqrt(outside) : inside;
}

}  // namespace

FlownReplay ReplayFlownPath(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc,
                            const Eigen::MatrixXd& C, double Ts,
                            const std::vector<Eigen::VectorXd>& states,
                            const std::vector<Eigen::VectorXd>& inputs,
                            const std::vector<geometry::Box>& boxes, int points,
                            double tolerance_m) {
  const Eigen::Index nx = Ac.rows(), nu = Bc.cols();
  // [[Ac, Bc], [0, 0]] τ, exponentiated at every replay time of a sample.
  std::vector<Eigen::MatrixXd> transitions;
  for (int i = 1; i <= points; ++i) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nx + nu, nx + nu);
    M.topLeftCorner(nx, nx) = Ac;
    M.topRightCorner(nx, nu) = Bc;
    transitions.push_back((M * (Ts * i / points)).exp().topRows(nx));
  }
  FlownReplay out;
  out.max_abs_state = Eigen::VectorXd::Zero(nx);
  for (const Eigen::VectorXd& x : states) {
    out.max_abs_state = out.max_abs_state.cwiseMax(x.cwiseAbs());
  }
  Eigen::VectorXd xu(nx + nu);
  for (std::size_t k = 0; k < inputs.size() && k + 1 < states.size(); ++k) {
    xu << states[k], inputs[k];
    bool penetrates = false;
    for (int i = 0; i < points; ++i) {
      const Eigen::VectorXd x = transitions[static_cast<std::size_t>(i)] * xu;
      out.max_abs_state = out.max_abs_state.cwiseMax(x.cwiseAbs());
      const Eigen::Vector3d p = C * x;
      for (const geometry::Box& box : boxes) {
        const double d = DistanceToBox(p, box);
        out.min_signed_distance = std::min(out.min_signed_distance, d);
        penetrates = penetrates || d < -tolerance_m;
      }
      if (i + 1 == points) {
        out.max_end_error = std::max(out.max_end_error, (x - states[k + 1]).cwiseAbs().maxCoeff());
      }
    }
    out.penetrating_samples += penetrates ? 1 : 0;
  }
  return out;
}

}  // namespace hmpc::test
