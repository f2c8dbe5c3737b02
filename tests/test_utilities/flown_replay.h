#pragma once

/// @file
/// An independent replay of a flown trajectory, for tests: every executed
/// sample is flown again through the continuous model with its input held,
/// at `points` equally spaced times, with its own matrix exponentials (not
/// mpc::SampleFlow), and each point is checked against boxes and limits. It
/// is the oracle for the certified checks of mpc/flown_path.h and
/// geometry/curve_check.h: dense sampling, no bounds.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"

namespace hmpc::test {

/// What the replay saw.
struct FlownReplay {
  /// Least signed distance of a replayed position to the boxes [m] (+inf without boxes).
  double min_signed_distance = std::numeric_limits<double>::infinity();
  /// Samples with a replayed position inside a box shrunk by the tolerance.
  int penetrating_samples = 0;
  /// Largest |replayed end of a sample − the next reported state|, over the states.
  double max_end_error = 0.0;
  /// Per state: the largest |x_s| at the replayed points (the samples included).
  Eigen::VectorXd max_abs_state;
};

/// Replays samples k = 0..K−1 from states[k] under inputs[k] (K = inputs.size(),
/// states has K + 1 entries) through ẋ = Ac x + Bc u at `points` times per
/// sample of length Ts, positions p = C x.
[[nodiscard]] FlownReplay ReplayFlownPath(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc,
                                          const Eigen::MatrixXd& C, double Ts,
                                          const std::vector<Eigen::VectorXd>& states,
                                          const std::vector<Eigen::VectorXd>& inputs,
                                          const std::vector<geometry::Box>& boxes, int points = 200,
                                          double tolerance_m = 1e-6);

}  // namespace hmpc::test
