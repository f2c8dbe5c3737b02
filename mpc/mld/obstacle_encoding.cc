#include "hmpc/mpc/mld/obstacle_encoding.h"

#include <cmath>
#include <sstream>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {
namespace {

std::string Describe(const geometry::Box& b) {
  std::ostringstream out;
  out << "[" << b.min_W.transpose() << "] .. [" << b.max_W.transpose() << "]";
  return out.str();
}

using geometry::kBoxFaceNames;

void CheckModel(const DiscreteModel& model) {
  const int nx = model.num_states();
  HMPC_THROW_UNLESS(model.Ad.rows() == nx && model.Ad.cols() == nx && model.Bd.rows() == nx &&
                        model.C.cols() == nx,
                    "DiscreteModel Ad, Bd, C are inconsistent");
  HMPC_THROW_UNLESS(static_cast<int>(model.state_names.size()) == nx &&
                        static_cast<int>(model.input_names.size()) == model.num_inputs(),
                    "DiscreteModel names: " + std::to_string(model.state_names.size()) +
                        " state and " + std::to_string(model.input_names.size()) +
                        " input names for " + std::to_string(nx) + " states and " +
                        std::to_string(model.num_inputs()) + " inputs");
}

}  // namespace

std::optional<std::array<int, 3>> FindPositionStates(const Eigen::MatrixXd& C) {
  if (C.rows() != 3) return std::nullopt;
  std::array<int, 3> index{};
  for (int r = 0; r < 3; ++r) {
    int found = -1;
    for (int i = 0; i < C.cols(); ++i) {
      if (C(r, i) == 0.0) continue;
      if (C(r, i) != 1.0 || found >= 0) return std::nullopt;
      found = i;
    }
    if (found < 0) return std::nullopt;
    index[static_cast<std::size_t>(r)] = found;
  }
  return index;
}

std::array<int, 3> PositionStates(const Eigen::MatrixXd& C) {
  const std::optional<std::array<int, 3>> index = FindPositionStates(C);
  HMPC_THROW_UNLESS(index.has_value(), "C (" + std::to_string(C.rows()) + "x" +
                                           std::to_string(C.cols()) +
                                           ") must have 3 rows, each selecting one state (a "
                                           "single 1, zeros elsewhere)");
  return *index;
}

void CheckObstacles(const std::vector<geometry::Box>& obstacles, const geometry::Box& workspace) {
  HMPC_THROW_UNLESS(workspace.IsValid(),
                    "workspace " + Describe(workspace) + " is not a valid box (finite, min < max)");
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    const geometry::Box& b = obstacles[j];
    HMPC_THROW_UNLESS(b.IsValid(), "obstacle " + std::to_string(j) + " " + Describe(b) +
                                       " has no interior (needs finite min < max on every axis)");
    const bool meets = (b.min_W.array() < workspace.max_W.array()).all() &&
                       (b.max_W.array() > workspace.min_W.array()).all();
    HMPC_THROW_UNLESS(meets, "obstacle " + std::to_string(j) + " " + Describe(b) +
                                 " lies outside the workspace " + Describe(workspace));
  }
}

StateBounds DefaultR50StateBounds(const std::vector<std::string>& names,
                                  const geometry::Box& workspace) {
  const std::vector<std::string> expected = {"x", "y", "z", "u", "w",   "q", "theta",
                                             "a", "v", "p", "r", "phi", "b", "psi"};
  HMPC_THROW_UNLESS(
      names == expected,
      "DefaultR50StateBounds needs the R-50 states x y z u w q theta a v p r phi b psi");
  HMPC_THROW_UNLESS(workspace.IsValid(), "workspace " + Describe(workspace) + " is not valid");
  StateBounds b;
  b.lower.resize(14);
  b.upper.resize(14);
  const std::array<double, 14> limit = {0,    0,     0,    100.0, 100.0, 10.0, 10.0,
                                        10.0, 100.0, 10.0, 10.0,  10.0,  10.0, 10.0};
  for (int i = 0; i < 14; ++i) {
    b.lower[i] = -limit[static_cast<std::size_t>(i)];
    b.upper[i] = limit[static_cast<std::size_t>(i)];
  }
  b.lower.head<3>() = workspace.min_W;
  b.upper.head<3>() = workspace.max_W;
  return b;
}

StateBounds ReachableStateBounds(const DiscreteModel& model, const Eigen::VectorXd& x0,
                                 const Eigen::VectorXd& u_lower, const Eigen::VectorXd& u_upper,
                                 int horizon, const geometry::Box& workspace) {
  CheckModel(model);
  const int nx = model.num_states(), nu = model.num_inputs();
  HMPC_THROW_UNLESS(horizon >= 1, "horizon = " + std::to_string(horizon) + "; must be >= 1");
  HMPC_THROW_UNLESS(x0.size() == nx && x0.allFinite(), "x0 must be finite with nx entries");
  HMPC_THROW_UNLESS(u_lower.size() == nu && u_upper.size() == nu && u_lower.allFinite() &&
                        u_upper.allFinite() && (u_lower.array() <= u_upper.array()).all(),
                    "input bounds must be finite intervals with nu entries");
  HMPC_THROW_UNLESS(workspace.IsValid(), "workspace " + Describe(workspace) + " is not valid");
  // x_k = Ad^k x0 + Σ_{i<k} Ad^{k−1−i} Bd u_i: per state, the max (min) over the
  // input box picks each input's bound by the sign of its coefficient.
  const Eigen::VectorXd mid = 0.5 * (u_lower + u_upper);
  const Eigen::VectorXd half = 0.5 * (u_upper - u_lower);
  StateBounds b{x0, x0};
  Eigen::VectorXd free = x0;                           // Ad^k x0
  Eigen::VectorXd center = Eigen::VectorXd::Zero(nx);  // Σ Ad^{k−1−i} Bd mid
  Eigen::VectorXd radius = Eigen::VectorXd::Zero(nx);  // Σ |Ad^{k−1−i} Bd| half
  Eigen::MatrixXd power_B = model.Bd;                  // Ad^j Bd, j = k − 1 − i
  for (int k = 1; k < horizon; ++k) {
    // Going from k−1 to k: the new input u_{k−1} enters through Bd, the older
    // ones through one more power of Ad.
    free = model.Ad * free;
    center = model.Ad * center + model.Bd * mid;
    radius.setZero();
    power_B = model.Bd;
    for (int j = 0; j < k; ++j) {
      radius += power_B.cwiseAbs() * half;
      power_B = model.Ad * power_B;
    }
    b.lower = b.lower.cwiseMin(free + center - radius);
    b.upper = b.upper.cwiseMax(free + center + radius);
  }
  const std::array<int, 3> p = PositionStates(model.C);
  for (int r = 0; r < 3; ++r) {
    const int i = p[static_cast<std::size_t>(r)];
    b.lower[i] = std::max(b.lower[i], workspace.min_W[r]);
    b.upper[i] = std::min(b.upper[i], workspace.max_W[r]);
    b.lower[i] = std::min(b.lower[i], x0[i]);  // x0 itself must stay inside
    b.upper[i] = std::max(b.upper[i], x0[i]);
  }
  return b;
}

PaperObstacleModel BuildPaperObstacleModel(const DiscreteModel& model,
                                           const std::vector<geometry::Box>& obstacles,
                                           const StateBounds& state_bounds,
                                           const Eigen::VectorXd& u_lower,
                                           const Eigen::VectorXd& u_upper, double epsilon) {
  CheckModel(model);
  const int nx = model.num_states();
  const std::array<int, 3> p = PositionStates(model.C);
  HMPC_THROW_UNLESS(state_bounds.lower.size() == nx && state_bounds.upper.size() == nx,
                    "state bounds have sizes " + std::to_string(state_bounds.lower.size()) + "/" +
                        std::to_string(state_bounds.upper.size()) + "; expected " +
                        std::to_string(nx));
  geometry::Box position_box;
  for (int r = 0; r < 3; ++r) {
    const int i = p[static_cast<std::size_t>(r)];
    HMPC_THROW_UNLESS(std::isfinite(state_bounds.lower[i]) && std::isfinite(state_bounds.upper[i]),
                      "state '" + model.state_names[static_cast<std::size_t>(i)] +
                          "' (a position) needs finite bounds for the face propositions' big-M");
    position_box.min_W[r] = state_bounds.lower[i];
    position_box.max_W[r] = state_bounds.upper[i];
  }
  CheckObstacles(obstacles, position_box);

  MldBuilder b(model.state_names, model.input_names, state_bounds.lower, state_bounds.upper,
               u_lower, u_upper, epsilon);
  PaperObstacleModel out{MldSystem{}, MldSystem{}, b, PwaSystem{}, {}, {}, -1};
  const Eigen::VectorXd no_input = Eigen::VectorXd::Zero(model.num_inputs());
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    const std::array<FaceHalfSpace, 6> faces = BoxFaces(obstacles[j]);
    std::array<int, 6> face_binaries{};
    PwaRegion region;
    region.name = "box" + std::to_string(j);
    region.Hx = Eigen::MatrixXd::Zero(6, nx);
    region.Hu = Eigen::MatrixXd::Zero(6, model.num_inputs());
    region.K.resize(6);
    for (int f = 0; f < 6; ++f) {
      // The inner side of face f is −g·p ≤ −h (closed: the face belongs to the box).
      Eigen::VectorXd a = Eigen::VectorXd::Zero(nx);
      for (int r = 0; r < 3; ++r) a[p[static_cast<std::size_t>(r)]] = -faces[f].g[r];
      face_binaries[static_cast<std::size_t>(f)] =
          b.AddProposition(region.name + "_in_" + kBoxFaceNames[static_cast<std::size_t>(f)],
                           MldExpression::Affine(a, {}, faces[f].h));
      region.Hx.row(f) = a.transpose();
      region.K[f] = -faces[f].h;
    }
    out.face_binaries.push_back(face_binaries);
    out.inside_binaries.push_back(
        b.AddAnd(region.name + "_inside", {face_binaries.begin(), face_binaries.end()}));
    region.dynamics =
        AffineDynamics{Eigen::MatrixXd::Identity(nx, nx),
                       Eigen::MatrixXd::Zero(nx, model.num_inputs()), Eigen::VectorXd::Zero(nx)};
    out.pwa.regions.push_back(region);
  }
  if (obstacles.size() == 1) {
    out.trapped_binary = out.inside_binaries[0];
  } else if (obstacles.size() > 1) {
    out.trapped_binary = b.AddOr("trapped", out.inside_binaries);
  }
  // The same logic without the trap: x+ = Ad x + Bd u for every state.
  MldBuilder never_trapped = b;
  for (int i = 0; i < nx; ++i) {
    never_trapped.SetStateUpdate(
        i, MldExpression::Affine(model.Ad.row(i).transpose(), model.Bd.row(i).transpose(), 0.0));
  }
  never_trapped.SetOutput(model.C);
  out.never_trapped_mld = never_trapped.Build();
  for (int i = 0; i < nx; ++i) {
    const MldExpression free_flight =
        MldExpression::Affine(model.Ad.row(i).transpose(), model.Bd.row(i).transpose(), 0.0);
    if (out.trapped_binary < 0) {
      b.SetStateUpdate(i, free_flight);
      continue;
    }
    const int z = b.AddIfThenElse("next_" + model.state_names[static_cast<std::size_t>(i)],
                                  out.trapped_binary, MldExpression::State(nx, i), free_flight);
    MldExpression e;
    e.z = {{z, 1.0}};
    b.SetStateUpdate(i, e);
  }
  b.SetOutput(model.C);
  out.mld = b.Build();
  out.builder = b;
  out.pwa.state_names = model.state_names;
  out.pwa.input_names = model.input_names;
  out.pwa.otherwise = AffineDynamics{model.Ad, model.Bd, Eigen::VectorXd::Zero(nx)};
  return out;
}

}  // namespace hmpc::mpc
