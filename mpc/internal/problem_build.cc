#include "hmpc/mpc/internal/problem_build.h"

#include <string>

namespace hmpc::mpc::internal {

PathPoints MakePathPoints(const Build& b) {
  PathPoints points;
  if (!b.P.on_flown_path()) return points;
  const PathPointMaps& path = b.avoid().path;
  const int q = path.points;
  points.per_sample = q + 1;
  points.nx = b.nx;
  points.offsets.resize(b.N * (q + 1) * b.nx);
  for (int k = 0; k < b.N; ++k) {
    for (int i = 0; i <= q; ++i) {
      auto offset = points.offsets.segment((k * points.per_sample + i) * b.nx, b.nx);
      if (i == 0 || i == q) {
        offset = b.c(k + (i == 0 ? 0 : 1));
      } else {
        offset.noalias() = path.Phi[static_cast<std::size_t>(i - 1)] * b.c(k);
      }
    }
  }
  return points;
}

// The base rows AddBaseRows() writes (its capacity, exact for the avoid
// formulation).
int NumBaseRows(const Build& b) {
  int limited = 0;
  for (int i = 0; i < b.spec.limits.bound.size(); ++i) limited += b.spec.limits.IsLimited(i);
  const int points = b.N + (b.P.on_flown_path() ? b.N * (b.avoid().path.points - 1) : 0);
  return points * (3 + limited) + (b.spec.terminal == TerminalKind::kEquality ? b.nx : 0);
}

// The margins of sample k's points, and of the sample point x_k shared by
// samples k − 1 and k (the larger); zero without path points.
const Eigen::VectorXd& SampleMargin(const Build& b, const Eigen::VectorXd& none, int k) {
  if (!b.P.on_flown_path()) return none;
  const AvoidEncoding& avoid = b.avoid();
  if (k == 0 && avoid.first_path_margins.state.size() > 0) return avoid.first_path_margins.state;
  return avoid.path_margins.state;
}

// The rows that hold whatever the binaries: workspace and limits at p_1..p_N
// (and at the path points between), and the terminal equality; over w's
// leading `cols` entries. The workspace rows' places go to `workspace_rows`.
void AddBaseRows(const Build& b, const PathPoints& points, Rows* rows,
                 WorkspaceRows* workspace_rows) {
  const std::array<int, 3> none_yet = {-1, -1, -1};
  workspace_rows->per_sample = points.per_sample;
  workspace_rows->at_sample.assign(static_cast<std::size_t>(b.N + 1), none_yet);
  workspace_rows->at_point.assign(static_cast<std::size_t>(b.N * points.per_sample), none_yet);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(b.nx);
  const auto shared_margin = [&](int k) -> Eigen::VectorXd {
    return k < b.N ? SampleMargin(b, none, k - 1).cwiseMax(SampleMargin(b, none, k))
                   : SampleMargin(b, none, k - 1);
  };
  const char* axis_names[3] = {"x", "y", "z"};
  // `tag` names the point (k, or k.i) when the rows are named.
  const auto add_workspace = [&](const auto& map, const auto& offset, const Eigen::VectorXd& margin,
                                 const std::string& tag, std::array<int, 3>* where) {
    for (int r = 0; r < 3; ++r) {
      const int i = b.position[static_cast<std::size_t>(r)];
      (*where)[static_cast<std::size_t>(r)] = rows->size();
      rows->Add(map.row(i), b.spec.workspace.min_W[r] + margin[i] - offset[i],
                b.spec.workspace.max_W[r] - margin[i] - offset[i],
                rows->named() ? "ws" + tag + "_" + axis_names[r] : std::string());
    }
  };
  const auto add_limits = [&](const auto& map, const auto& offset, const Eigen::VectorXd& margin,
                              const std::string& tag) {
    for (int i = 0; i < b.spec.limits.bound.size(); ++i) {
      if (!b.spec.limits.IsLimited(i)) continue;
      const double L = b.spec.limits.bound[i] - margin[i];
      rows->Add(map.row(i), -L - offset[i], L - offset[i],
                rows->named()
                    ? "lim" + tag + "_" + b.spec.model.state_names[static_cast<std::size_t>(i)]
                    : std::string());
    }
  };
  for (int k = 1; k <= b.N; ++k) {
    const Eigen::VectorXd margin = shared_margin(k);
    const std::string tag = rows->named() ? std::to_string(k) : std::string();
    add_workspace(b.S(k), b.c(k), margin, tag,
                  &workspace_rows->at_sample[static_cast<std::size_t>(k)]);
    add_limits(b.S(k), b.c(k), margin, tag);
  }
  Eigen::MatrixXd map(b.nx, b.cols);
  for (int k = 0; k < b.N && b.P.on_flown_path(); ++k) {
    const Eigen::VectorXd& margin = SampleMargin(b, none, k);
    for (int i = 1; i < b.avoid().path.points; ++i) {
      points.StateMap(b, k, i, &map);
      const std::string tag =
          rows->named() ? std::to_string(k) + "." + std::to_string(i) : std::string();
      add_workspace(map, points.StateOffset(k, i), margin, tag,
                    &workspace_rows->at_point[static_cast<std::size_t>(k * points.per_sample + i)]);
      add_limits(map, points.StateOffset(k, i), margin, tag);
    }
  }
  if (b.spec.terminal == TerminalKind::kEquality) {
    for (int i = 0; i < b.nx; ++i) {
      const double rhs = b.spec.x_goal[i] - b.c(b.N)[i];
      rows->Add(b.S(b.N).row(i), rhs, rhs,
                "goal_" + b.spec.model.state_names[static_cast<std::size_t>(i)]);
    }
  }
}

}  // namespace hmpc::mpc::internal
