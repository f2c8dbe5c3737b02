#include "hmpc/mpc/internal/problem_build.h"

#include <string>

#include "hmpc/geometry/contract.h"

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

namespace {

// Calls row(map, state, lower, upper, name) for every base row in AddBaseRows()'s
// order: the row is map.row(state) (the point's nx × cols state map; nullptr
// when !with_maps, which skips forming it) between lower and upper, and name()
// gives its name. point(k, i) comes first for each point (i = 0: the sample
// x_k; path points k.i, 1 ≤ i < q), and once more with k = −1 before the
// terminal equality's rows.
template <typename Point, typename Row>
void ForEachBaseRow(const Build& b, const PathPoints& points, bool with_maps, Point&& point,
                    Row&& row) {
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(b.nx);
  const auto shared_margin = [&](int k) -> Eigen::VectorXd {
    return k < b.N ? SampleMargin(b, none, k - 1).cwiseMax(SampleMargin(b, none, k))
                   : SampleMargin(b, none, k - 1);
  };
  const char* axis_names[3] = {"x", "y", "z"};
  const std::vector<std::string>& state_names = b.spec.model.state_names;
  // The workspace rows, then the limits' rows, of one point; `tag` names it.
  const auto point_rows = [&](const Eigen::MatrixXd* map, const auto& offset,
                              const Eigen::VectorXd& margin, const auto& tag) {
    for (int r = 0; r < 3; ++r) {
      const int i = b.position[static_cast<std::size_t>(r)];
      row(map, i, b.spec.workspace.min_W[r] + margin[i] - offset[i],
          b.spec.workspace.max_W[r] - margin[i] - offset[i], [&] {
            return "ws" + tag() + "_" + axis_names[r];
          });
    }
    for (int i = 0; i < b.spec.limits.bound.size(); ++i) {
      if (!b.spec.limits.IsLimited(i)) continue;
      const double L = b.spec.limits.bound[i] - margin[i];
      row(map, i, -L - offset[i], L - offset[i], [&] {
        return "lim" + tag() + "_" + state_names[static_cast<std::size_t>(i)];
      });
    }
  };
  Eigen::MatrixXd map;
  for (int k = 1; k <= b.N; ++k) {
    point(k, 0);
    if (with_maps) map = b.S(k);
    point_rows(with_maps ? &map : nullptr, b.c(k), shared_margin(k), [&] {
      return std::to_string(k);
    });
  }
  for (int k = 0; k < b.N && b.P.on_flown_path(); ++k) {
    const Eigen::VectorXd& margin = SampleMargin(b, none, k);
    for (int i = 1; i < b.avoid().path.points; ++i) {
      point(k, i);
      if (with_maps) points.StateMap(b, k, i, &map);
      point_rows(with_maps ? &map : nullptr, points.StateOffset(k, i), margin, [&] {
        return std::to_string(k) + "." + std::to_string(i);
      });
    }
  }
  if (b.spec.terminal == TerminalKind::kEquality) {
    point(-1, 0);
    if (with_maps) map = b.S(b.N);
    for (int i = 0; i < b.nx; ++i) {
      const double rhs = b.spec.x_goal[i] - b.c(b.N)[i];
      row(with_maps ? &map : nullptr, i, rhs, rhs, [&] {
        return "goal_" + state_names[static_cast<std::size_t>(i)];
      });
    }
  }
}

}  // namespace

void AddBaseRows(const Build& b, const PathPoints& points, Rows* rows,
                 WorkspaceRows* workspace_rows) {
  const std::array<int, 3> none_yet = {-1, -1, -1};
  workspace_rows->per_sample = points.per_sample;
  workspace_rows->at_sample.assign(static_cast<std::size_t>(b.N + 1), none_yet);
  workspace_rows->at_point.assign(static_cast<std::size_t>(b.N * points.per_sample), none_yet);
  std::array<int, 3>* where = nullptr;  // the workspace rows of the current point
  int axis = 0;
  ForEachBaseRow(
      b, points, /*with_maps=*/true,
      [&](int k, int i) {
        where =
            k < 0 ? nullptr
            : i == 0
                ? &workspace_rows->at_sample[static_cast<std::size_t>(k)]
                : &workspace_rows->at_point[static_cast<std::size_t>(k * points.per_sample + i)];
        axis = 0;
      },
      [&](const Eigen::MatrixXd* map, int state, double lo, double up, const auto& name) {
        if (where != nullptr && axis < 3) (*where)[static_cast<std::size_t>(axis++)] = rows->size();
        rows->Add(map->row(state), lo, up, rows->named() ? name() : std::string());
      });
}

void BaseRowBounds(const Build& b, const PathPoints& points, Eigen::VectorXd* lower,
                   Eigen::VectorXd* upper) {
  int r = 0;
  ForEachBaseRow(
      b, points, /*with_maps=*/false, [](int, int) {},
      [&](const Eigen::MatrixXd*, int, double lo, double up, const auto&) {
        (*lower)[r] = lo;
        (*upper)[r] = up;
        ++r;
      });
  HMPC_DEMAND(r == lower->size() && r == upper->size());
}

}  // namespace hmpc::mpc::internal
