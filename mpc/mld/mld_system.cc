#include "hmpc/mpc/mld/mld_system.h"

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

std::string Shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

void CheckMatrix(const Eigen::MatrixXd& m, const char* name, Eigen::Index rows, Eigen::Index cols,
                 const char* why) {
  HMPC_THROW_UNLESS(m.rows() == rows && m.cols() == cols,
                    std::string("MldSystem::") + name + " is " + Shape(m) + "; expected " +
                        std::to_string(rows) + "x" + std::to_string(cols) + " (" + why + ")");
}

void CheckNames(const std::vector<std::string>& names, const char* field, Eigen::Index count) {
  HMPC_THROW_UNLESS(names.empty() || static_cast<Eigen::Index>(names.size()) == count,
                    std::string("MldSystem::") + field + " has " + std::to_string(names.size()) +
                        " names; expected 0 or " + std::to_string(count));
}

void CheckArguments(const MldSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                    const Eigen::VectorXd& delta, const Eigen::VectorXd& z) {
  HMPC_THROW_UNLESS(
      x.size() == s.num_states() && u.size() == s.num_inputs() &&
          delta.size() == s.num_binaries() && z.size() == s.num_auxiliaries(),
      "sizes of x, u, delta, z are " + std::to_string(x.size()) + ", " + std::to_string(u.size()) +
          ", " + std::to_string(delta.size()) + ", " + std::to_string(z.size()) + "; the MLD has " +
          std::to_string(s.num_states()) + ", " + std::to_string(s.num_inputs()) + ", " +
          std::to_string(s.num_binaries()) + ", " + std::to_string(s.num_auxiliaries()));
}

}  // namespace

void CheckShapes(const MldSystem& s) {
  const Eigen::Index nx = s.A.rows();
  const Eigen::Index nu = s.B1.cols();
  const Eigen::Index nd = s.B2.cols();
  const Eigen::Index nz = s.B3.cols();
  const Eigen::Index ny = s.C.rows();
  const Eigen::Index ne = s.E5.size();
  CheckMatrix(s.A, "A", nx, nx, "square");
  CheckMatrix(s.B1, "B1", nx, nu, "rows of A x columns of B1");
  CheckMatrix(s.B2, "B2", nx, nd, "rows of A x columns of B2");
  CheckMatrix(s.B3, "B3", nx, nz, "rows of A x columns of B3");
  CheckMatrix(s.C, "C", ny, nx, "rows of C x rows of A");
  CheckMatrix(s.D1, "D1", ny, nu, "rows of C x columns of B1");
  CheckMatrix(s.D2, "D2", ny, nd, "rows of C x columns of B2");
  CheckMatrix(s.D3, "D3", ny, nz, "rows of C x columns of B3");
  CheckMatrix(s.E1, "E1", ne, nu, "rows of E5 x columns of B1");
  CheckMatrix(s.E2, "E2", ne, nd, "rows of E5 x columns of B2");
  CheckMatrix(s.E3, "E3", ne, nz, "rows of E5 x columns of B3");
  CheckMatrix(s.E4, "E4", ne, nx, "rows of E5 x rows of A");
  CheckNames(s.state_names, "state_names", nx);
  CheckNames(s.input_names, "input_names", nu);
  CheckNames(s.binary_names, "binary_names", nd);
  CheckNames(s.auxiliary_names, "auxiliary_names", nz);
  CheckNames(s.row_names, "row_names", ne);
}

Eigen::VectorXd NextState(const MldSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                          const Eigen::VectorXd& delta, const Eigen::VectorXd& z) {
  CheckArguments(s, x, u, delta, z);
  return s.A * x + s.B1 * u + s.B2 * delta + s.B3 * z;
}

Eigen::VectorXd Output(const MldSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                       const Eigen::VectorXd& delta, const Eigen::VectorXd& z) {
  CheckArguments(s, x, u, delta, z);
  return s.C * x + s.D1 * u + s.D2 * delta + s.D3 * z;
}

Eigen::VectorXd RowResiduals(const MldSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                             const Eigen::VectorXd& delta, const Eigen::VectorXd& z) {
  CheckArguments(s, x, u, delta, z);
  return s.E2 * delta + s.E3 * z - s.E1 * u - s.E4 * x - s.E5;
}

bool SatisfiesRows(const MldSystem& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                   const Eigen::VectorXd& delta, const Eigen::VectorXd& z, double tolerance) {
  const Eigen::VectorXd r = RowResiduals(s, x, u, delta, z);
  return r.size() == 0 || r.maxCoeff() <= tolerance;
}

}  // namespace hmpc::mpc
