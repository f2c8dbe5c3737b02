#include "hmpc/mpc/mld/pwa_system.h"

#include <cmath>
#include <sstream>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void CheckDynamics(const AffineDynamics& d, int nx, int nu, const std::string& what) {
  HMPC_THROW_UNLESS(d.A.rows() == nx && d.A.cols() == nx && d.B.rows() == nx && d.B.cols() == nu &&
                        d.f.size() == nx,
                    what + ": A, B, f must be " + std::to_string(nx) + "x" + std::to_string(nx) +
                        ", " + std::to_string(nx) + "x" + std::to_string(nu) + ", " +
                        std::to_string(nx));
  HMPC_THROW_UNLESS(d.A.allFinite() && d.B.allFinite() && d.f.allFinite(),
                    what + ": has a non-finite entry");
}

MldExpression DynamicsRow(const AffineDynamics& d, int i) {
  return MldExpression::Affine(d.A.row(i).transpose(), d.B.row(i).transpose(), d.f[i]);
}

}  // namespace

void CheckPwaSystem(const PwaSystem& s, const Eigen::VectorXd& x_lower,
                    const Eigen::VectorXd& x_upper, const Eigen::VectorXd& u_lower,
                    const Eigen::VectorXd& u_upper) {
  const int nx = s.num_states(), nu = s.num_inputs();
  HMPC_THROW_UNLESS(
      x_lower.size() == nx && x_upper.size() == nx && u_lower.size() == nu && u_upper.size() == nu,
      "bounds must have sizes nx = " + std::to_string(nx) + " and nu = " + std::to_string(nu));
  HMPC_THROW_UNLESS(!s.regions.empty(), "PwaSystem has no region");
  if (s.otherwise) CheckDynamics(*s.otherwise, nx, nu, "PwaSystem::otherwise");
  for (const PwaRegion& region : s.regions) {
    const std::string what = "PwaSystem region '" + region.name + "'";
    const Eigen::Index r = region.K.size();
    HMPC_THROW_UNLESS(region.Hx.rows() == r && region.Hx.cols() == nx && region.Hu.rows() == r &&
                          region.Hu.cols() == nu,
                      what + ": Hx, Hu must be " + std::to_string(r) + "x" + std::to_string(nx) +
                          ", " + std::to_string(r) + "x" + std::to_string(nu) + " (rows of K)");
    HMPC_THROW_UNLESS(region.Hx.allFinite() && region.Hu.allFinite() && region.K.allFinite(),
                      what + ": Hx, Hu, K have a non-finite entry");
    CheckDynamics(region.dynamics, nx, nu, what);
    // Per row: the smallest value of h·(x, u) − K within the bounds must be < 0,
    // or the row (and the region) has no interior there.
    for (Eigen::Index j = 0; j < r; ++j) {
      double min_value = -region.K[j];
      for (int i = 0; i < nx + nu; ++i) {
        const double coef = i < nx ? region.Hx(j, i) : region.Hu(j, i - nx);
        if (coef == 0.0) continue;
        const double lo = i < nx ? x_lower[i] : u_lower[i - nx];
        const double up = i < nx ? x_upper[i] : u_upper[i - nx];
        min_value += std::min(coef * lo, coef * up);  // −∞ if the bound is infinite
      }
      HMPC_THROW_UNLESS(min_value < 0.0, what + ": row " + std::to_string(j) +
                                             " holds nowhere strictly within the bounds (min of "
                                             "h'(x,u) - K is " +
                                             Number(min_value) + "); the region has no interior");
    }
    // Axis-aligned rows: intersect the intervals exactly.
    bool axis_aligned = true;
    Eigen::VectorXd lo(nx + nu), up(nx + nu);
    lo << x_lower, u_lower;
    up << x_upper, u_upper;
    for (Eigen::Index j = 0; j < r && axis_aligned; ++j) {
      int nonzero = -1, count = 0;
      for (int i = 0; i < nx + nu; ++i) {
        const double coef = i < nx ? region.Hx(j, i) : region.Hu(j, i - nx);
        if (coef != 0.0) {
          nonzero = i;
          ++count;
        }
      }
      if (count != 1) {
        axis_aligned = count == 0;  // a row without coefficients was checked above
        continue;
      }
      const double coef = nonzero < nx ? region.Hx(j, nonzero) : region.Hu(j, nonzero - nx);
      const double limit = region.K[j] / coef;
      if (coef > 0) {
        up[nonzero] = std::min(up[nonzero], limit);
      } else {
        lo[nonzero] = std::max(lo[nonzero], limit);
      }
    }
    if (axis_aligned) {
      for (int i = 0; i < nx + nu; ++i) {
        const std::string name = i < nx ? s.state_names[i] : s.input_names[i - nx];
        HMPC_THROW_UNLESS(lo[i] < up[i], what + ": is empty or flat along '" + name + "' ([" +
                                             Number(lo[i]) + ", " + Number(up[i]) +
                                             "] within the bounds); the region has no interior");
      }
    }
  }
}

int FindRegion(const PwaSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  HMPC_THROW_UNLESS(
      x.size() == s.num_states() && u.size() == s.num_inputs(),
      "x, u have sizes " + std::to_string(x.size()) + ", " + std::to_string(u.size()));
  for (std::size_t i = 0; i < s.regions.size(); ++i) {
    const PwaRegion& r = s.regions[i];
    const Eigen::VectorXd slack = r.K - r.Hx * x - r.Hu * u;
    if (slack.size() == 0 || slack.minCoeff() >= 0.0) return static_cast<int>(i);
  }
  return -1;
}

std::optional<Eigen::VectorXd> NextState(const PwaSystem& s, const Eigen::VectorXd& x,
                                         const Eigen::VectorXd& u) {
  const int i = FindRegion(s, x, u);
  if (i < 0) {
    if (!s.otherwise) return std::nullopt;
    return s.otherwise->A * x + s.otherwise->B * u + s.otherwise->f;
  }
  const AffineDynamics& d = s.regions[static_cast<std::size_t>(i)].dynamics;
  return d.A * x + d.B * u + d.f;
}

PwaMld ToMld(const PwaSystem& s, const Eigen::VectorXd& x_lower, const Eigen::VectorXd& x_upper,
             const Eigen::VectorXd& u_lower, const Eigen::VectorXd& u_upper, double epsilon) {
  CheckPwaSystem(s, x_lower, x_upper, u_lower, u_upper);
  const int nx = s.num_states();
  MldBuilder b(s.state_names, s.input_names, x_lower, x_upper, u_lower, u_upper, epsilon);
  std::vector<int> region_binaries;
  for (const PwaRegion& region : s.regions) {
    std::vector<int> rows;
    for (Eigen::Index j = 0; j < region.K.size(); ++j) {
      rows.push_back(
          b.AddProposition(region.name + "_row" + std::to_string(j),
                           MldExpression::Affine(region.Hx.row(j).transpose(),
                                                 region.Hu.row(j).transpose(), -region.K[j])));
    }
    region_binaries.push_back(rows.size() == 1 ? rows[0] : b.AddAnd(region.name, rows));
  }
  // The chain, last region first; `next` holds the ELSE branch of each state.
  std::vector<MldExpression> next(static_cast<std::size_t>(nx));
  const AffineDynamics& last = s.otherwise ? *s.otherwise : s.regions.back().dynamics;
  for (int i = 0; i < nx; ++i) next[static_cast<std::size_t>(i)] = DynamicsRow(last, i);
  for (int r = static_cast<int>(s.regions.size()) - 1; r >= 0; --r) {
    const PwaRegion& region = s.regions[static_cast<std::size_t>(r)];
    for (int i = 0; i < nx; ++i) {
      const int z = b.AddIfThenElse(
          region.name + "_" + s.state_names[i], region_binaries[static_cast<std::size_t>(r)],
          DynamicsRow(region.dynamics, i), next[static_cast<std::size_t>(i)]);
      MldExpression e;
      e.z = {{z, 1.0}};
      next[static_cast<std::size_t>(i)] = e;
    }
  }
  for (int i = 0; i < nx; ++i) b.SetStateUpdate(i, next[static_cast<std::size_t>(i)]);
  if (!s.otherwise) {
    const int any = b.AddOr("some_region", region_binaries);
    MldExpression e;  // 1 − δ_any ≤ 0
    e.delta = {{any, -1.0}};
    e.constant = 1.0;
    b.AddInequality("some_region_holds", e);
  }
  PwaMld out{b.Build(), b, region_binaries};
  return out;
}

}  // namespace hmpc::mpc
