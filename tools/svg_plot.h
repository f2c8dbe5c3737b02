#pragma once

/// @file
/// An SVG picture of one planning query, in the manner of the seed's Figures 3
/// and 4: the workspace, the boxes, the guide path, the executed samples with
/// the path flown between them, and the predicted plans in a top (x-y) and a
/// side (x-z) view, and each input over time with its limits. In the top view a
/// box is labeled with its height range where the flown path crosses its
/// footprint (it passes over or under it), and every box is when there are few.
/// Plain data in, so it does not depend on how the plan was made.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"

namespace hmpc::tools {

/// What to draw. Positions in the world frame [m].
struct PlotData {
  std::string title;                       ///< Shown at the top.
  std::vector<geometry::Box> obstacles;    ///< As given (not inflated).
  std::vector<geometry::Box> inflated;     ///< Drawn dashed when clearance > 0; may be empty.
  std::vector<Eigen::Vector3d> guide;      ///< The guide path's waypoints; may be empty.
  std::optional<geometry::Box> workspace;  ///< Drawn as a frame; the views stop at it.
  std::vector<Eigen::Vector3d> executed;   ///< p(0), p(1), ... of the closed loop.
  /// The flown path through the samples (the held-input curve), finely
  /// sampled; empty draws the chords between the samples instead.
  std::vector<Eigen::Vector3d> flown;
  std::vector<std::vector<Eigen::Vector3d>> predicted;  ///< Each step's plan p_0..p_N.
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double sample_time_s = 1.0;            ///< Time between inputs [s], > 0.
  std::vector<std::string> input_names;  ///< One per input.
  std::vector<Eigen::VectorXd> inputs;   ///< u(0), u(1), ...; each input_names.size().
  Eigen::VectorXd input_lower;           ///< Limits, input_names.size() each.
  Eigen::VectorXd input_upper;
};

/// The picture as an SVG document (a standalone file, no external resources).
[[nodiscard]] std::string RenderSvg(const PlotData& data);

/// One warm-start strategy's work, for RenderAnytimeSvg().
struct AnytimeSeries {
  std::string name;
  /// The first step's (QP solves, relative gap) at each event that had an
  /// incumbent and a bound, in order; gap 0 is drawn at the floor.
  std::vector<Eigen::Vector2d> first_step_gap;
  std::vector<int> qp_solves_per_step;  ///< Over the closed loop.
};

/// `hmpc compare --svg`: per strategy, the first step's relative gap against
/// QP solves (log10 gap, floored at 1e-6), and the QP solves of every step.
[[nodiscard]] std::string RenderAnytimeSvg(const std::string& title,
                                           const std::vector<AnytimeSeries>& series);

}  // namespace hmpc::tools
