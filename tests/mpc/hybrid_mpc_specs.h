#pragma once

// The seed's step-0 spec (Section V) that the hybrid MPC problem's tests build
// on (hybrid_mpc_problem_test.cc, binary_hints_test.cc).

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"

namespace hmpc::test {

inline const geometry::Box kBox{Eigen::Vector3d::Constant(40), Eigen::Vector3d::Constant(60)};

inline Eigen::VectorXd PaperStart() {
  Eigen::VectorXd x(14);
  x << 5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  return x;
}

// The seed's setup (Section V) with a wide workspace (DESIGN.md, seed note 2) and
// weights that are not all 1, so that a misplaced weight shows.
inline mpc::HybridMpcSpec MakeSpec(mpc::Formulation formulation, mpc::TerminalKind terminal,
                                   bool segment_safe) {
  mpc::HybridMpcSpec spec;
  spec.model = mpc::Discretize(mpc::BuiltinModel("r50"), 1.0);
  spec.x_goal.resize(14);
  spec.x_goal << 80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  spec.u_lower = Eigen::VectorXd::Constant(4, -30);
  spec.u_upper = Eigen::VectorXd::Constant(4, 30);
  spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-200), Eigen::Vector3d::Constant(300)};
  spec.obstacles = {kBox};
  spec.horizon = 4;
  spec.terminal = terminal;
  spec.weights = mpc::HybridMpcWeights{0.7, 1.3, 2.5};
  if (formulation == mpc::Formulation::kPaper) {
    mpc::PaperEncoding paper;
    paper.state_bounds = mpc::DefaultR50StateBounds(spec.model.state_names, spec.workspace);
    paper.delta_weight = 0.4;
    paper.aux_weight = 0.9;
    spec.encoding = paper;
  } else {
    mpc::AvoidEncoding avoid;
    avoid.safety = segment_safe ? mpc::AvoidSafety::kSegments : mpc::AvoidSafety::kSamples;
    spec.encoding = avoid;
  }
  return spec;
}

}  // namespace hmpc::test
