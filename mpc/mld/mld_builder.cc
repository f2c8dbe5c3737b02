#include "hmpc/mpc/mld/mld_builder.h"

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

// Adds b to a, growing a where it is empty.
Eigen::VectorXd AddDense(Eigen::VectorXd a, const Eigen::VectorXd& b, double scale) {
  if (b.size() == 0) return a;
  if (a.size() == 0) return scale * b;
  HMPC_DEMAND(a.size() == b.size());
  return a + scale * b;
}

void Accumulate(std::vector<std::pair<int, double>>* into,
                const std::vector<std::pair<int, double>>& from, double scale) {
  for (const auto& [index, coef] : from) into->emplace_back(index, scale * coef);
}

// Merges repeated indices, so that interval arithmetic sees z − z as 0, not as [lo − hi, hi − lo].
void Merge(std::vector<std::pair<int, double>>* terms) {
  std::vector<std::pair<int, double>> merged;
  for (const auto& [index, coef] : *terms) {
    bool found = false;
    for (auto& m : merged) {
      if (m.first == index) {
        m.second += coef;
        found = true;
      }
    }
    if (!found) merged.emplace_back(index, coef);
  }
  terms->clear();
  for (const auto& m : merged) {
    if (m.second != 0.0) terms->push_back(m);
  }
}

}  // namespace

MldExpression MldExpression::Affine(Eigen::VectorXd a, Eigen::VectorXd b, double c) {
  MldExpression e;
  e.x = std::move(a);
  e.u = std::move(b);
  e.constant = c;
  return e;
}

MldExpression MldExpression::State(int nx, int i) {
  HMPC_THROW_UNLESS(0 <= i && i < nx, "state " + std::to_string(i) + " of " + std::to_string(nx));
  MldExpression e;
  e.x = Eigen::VectorXd::Unit(nx, i);
  return e;
}

MldExpression operator+(MldExpression a, const MldExpression& b) {
  a.x = AddDense(std::move(a.x), b.x, 1.0);
  a.u = AddDense(std::move(a.u), b.u, 1.0);
  Accumulate(&a.delta, b.delta, 1.0);
  Accumulate(&a.z, b.z, 1.0);
  Merge(&a.delta);
  Merge(&a.z);
  a.constant += b.constant;
  return a;
}

MldExpression operator-(MldExpression a, const MldExpression& b) {
  return a + (-1.0) * b;
}

MldExpression operator*(double s, MldExpression a) {
  a.x *= s;
  a.u *= s;
  for (auto& term : a.delta) term.second *= s;
  for (auto& term : a.z) term.second *= s;
  a.constant *= s;
  return a;
}

MldBuilder::MldBuilder(std::vector<std::string> state_names, std::vector<std::string> input_names,
                       Eigen::VectorXd x_lower, Eigen::VectorXd x_upper, Eigen::VectorXd u_lower,
                       Eigen::VectorXd u_upper, double epsilon)
    : state_names_(std::move(state_names)),
      input_names_(std::move(input_names)),
      x_lower_(std::move(x_lower)),
      x_upper_(std::move(x_upper)),
      u_lower_(std::move(u_lower)),
      u_upper_(std::move(u_upper)),
      epsilon_(epsilon) {
  const auto nx = static_cast<Eigen::Index>(state_names_.size());
  const auto nu = static_cast<Eigen::Index>(input_names_.size());
  HMPC_THROW_UNLESS(x_lower_.size() == nx && x_upper_.size() == nx,
                    "state bounds have sizes " + std::to_string(x_lower_.size()) + "/" +
                        std::to_string(x_upper_.size()) + "; expected " + std::to_string(nx) +
                        " (state names)");
  HMPC_THROW_UNLESS(u_lower_.size() == nu && u_upper_.size() == nu,
                    "input bounds have sizes " + std::to_string(u_lower_.size()) + "/" +
                        std::to_string(u_upper_.size()) + "; expected " + std::to_string(nu) +
                        " (input names)");
  for (Eigen::Index i = 0; i < nx; ++i) {
    HMPC_THROW_UNLESS(x_lower_[i] <= x_upper_[i],
                      "state '" + state_names_[i] + "' has bounds [" + Number(x_lower_[i]) + ", " +
                          Number(x_upper_[i]) + "]; need lower <= upper, no NaN");
  }
  for (Eigen::Index i = 0; i < nu; ++i) {
    HMPC_THROW_UNLESS(u_lower_[i] <= u_upper_[i],
                      "input '" + input_names_[i] + "' has bounds [" + Number(u_lower_[i]) + ", " +
                          Number(u_upper_[i]) + "]; need lower <= upper, no NaN");
  }
  HMPC_THROW_UNLESS(epsilon_ > 0.0 && std::isfinite(epsilon_),
                    "MldBuilder epsilon = " + Number(epsilon_) + "; must be finite and > 0");
  state_update_.resize(static_cast<std::size_t>(nx));
  C_ = Eigen::MatrixXd::Zero(0, nx);
}

void MldBuilder::CheckExpression(const MldExpression& f, const std::string& item, bool allow_delta,
                                 bool allow_z) const {
  HMPC_THROW_UNLESS(f.x.size() == 0 || f.x.size() == num_states(),
                    item + ": state coefficients have size " + std::to_string(f.x.size()) +
                        "; expected " + std::to_string(num_states()));
  HMPC_THROW_UNLESS(f.u.size() == 0 || f.u.size() == num_inputs(),
                    item + ": input coefficients have size " + std::to_string(f.u.size()) +
                        "; expected " + std::to_string(num_inputs()));
  HMPC_THROW_UNLESS(allow_delta || f.delta.empty(), item + ": may not involve binaries");
  HMPC_THROW_UNLESS(allow_z || f.z.empty(), item + ": may not involve auxiliaries");
  for (const auto& [index, coef] : f.delta) {
    HMPC_THROW_UNLESS(0 <= index && index < num_binaries(),
                      item + ": binary index " + std::to_string(index) + " is not defined yet");
  }
  for (const auto& [index, coef] : f.z) {
    HMPC_THROW_UNLESS(0 <= index && index < num_auxiliaries(),
                      item + ": auxiliary index " + std::to_string(index) + " is not defined yet");
  }
  const bool finite = f.x.allFinite() && f.u.allFinite() && std::isfinite(f.constant);
  HMPC_THROW_UNLESS(finite, item + ": has a non-finite coefficient");
}

void MldBuilder::CheckBinary(int delta, const std::string& item) const {
  HMPC_THROW_UNLESS(0 <= delta && delta < num_binaries(),
                    item + ": binary index " + std::to_string(delta) + " is not defined yet");
}

Interval MldBuilder::Range(const MldExpression& f, const std::string& item) const {
  CheckExpression(f, item, /*allow_delta=*/true, /*allow_z=*/true);
  Interval range{f.constant, f.constant};
  // Adds coef·[lo, hi]; a zero coefficient needs no bound at all.
  auto add = [&](double coef, double lo, double hi, const std::string& variable) {
    if (coef == 0.0) return;
    HMPC_THROW_UNLESS(std::isfinite(lo) && std::isfinite(hi),
                      item + ": " + variable + " needs finite bounds for its big-M, has [" +
                          Number(lo) + ", " + Number(hi) + "]");
    range.lower += std::min(coef * lo, coef * hi);
    range.upper += std::max(coef * lo, coef * hi);
  };
  for (int i = 0; i < static_cast<int>(f.x.size()); ++i) {
    add(f.x[i], x_lower_[i], x_upper_[i], "state '" + state_names_[i] + "'");
  }
  for (int i = 0; i < static_cast<int>(f.u.size()); ++i) {
    add(f.u[i], u_lower_[i], u_upper_[i], "input '" + input_names_[i] + "'");
  }
  for (const auto& [index, coef] : f.delta)
    add(coef, 0.0, 1.0, "binary '" + binary_names_[index] + "'");
  for (const auto& [index, coef] : f.z) {
    add(coef, aux_ranges_[index].lower, aux_ranges_[index].upper,
        "auxiliary '" + aux_names_[index] + "'");
  }
  return range;
}

void MldBuilder::AddRow(std::string name, MldExpression f) {
  rows_.push_back(Row{std::move(name), std::move(f)});
}

int MldBuilder::AddProposition(const std::string& name, const MldExpression& f) {
  const std::string item = "proposition '" + name + "'";
  CheckExpression(f, item, /*allow_delta=*/false, /*allow_z=*/false);
  const Interval range = Range(f, item);
  const int delta = num_binaries();
  binary_names_.push_back(name);
  MldExpression d;
  d.delta = {{delta, 1.0}};
  // δ = 1 → f ≤ 0:  f + M δ − M ≤ 0.
  big_ms_.push_back(BigMRecord{num_rows(), name, range.upper, true, f});
  AddRow(name + ".true", f + range.upper * d - MldExpression::Affine({}, {}, range.upper));
  // δ = 0 → f ≥ ε:  −f + (m − ε) δ + ε ≤ 0.
  big_ms_.push_back(BigMRecord{num_rows(), name, range.lower, false, f});
  AddRow(name + ".false",
         (-1.0) * f + (range.lower - epsilon_) * d + MldExpression::Affine({}, {}, epsilon_));
  items_.push_back(Item{Kind::kProposition, delta, f, {}, -1, {}});
  return delta;
}

int MldBuilder::AddFreeBinary(const std::string& name) {
  const int delta = num_binaries();
  binary_names_.push_back(name);
  items_.push_back(Item{Kind::kFree, delta, {}, {}, -1, {}});
  return delta;
}

int MldBuilder::AddAnd(const std::string& name, const std::vector<int>& deltas) {
  const std::string item = "AND '" + name + "'";
  HMPC_THROW_UNLESS(!deltas.empty(), item + ": needs at least one operand");
  for (const int d : deltas) CheckBinary(d, item);
  const int out = num_binaries();
  binary_names_.push_back(name);
  MldExpression sum;
  for (std::size_t i = 0; i < deltas.size(); ++i) {
    MldExpression row;  // δ − δi ≤ 0
    row.delta = {{out, 1.0}, {deltas[i], -1.0}};
    AddRow(name + ".le" + std::to_string(i), row);
    sum.delta.emplace_back(deltas[i], 1.0);
  }
  // Σ δi − (n − 1) − δ ≤ 0
  sum.delta.emplace_back(out, -1.0);
  sum.constant = -static_cast<double>(deltas.size() - 1);
  AddRow(name + ".ge", sum);
  items_.push_back(Item{Kind::kAnd, out, {}, {}, -1, deltas});
  return out;
}

int MldBuilder::AddOr(const std::string& name, const std::vector<int>& deltas) {
  const std::string item = "OR '" + name + "'";
  HMPC_THROW_UNLESS(!deltas.empty(), item + ": needs at least one operand");
  for (const int d : deltas) CheckBinary(d, item);
  const int out = num_binaries();
  binary_names_.push_back(name);
  MldExpression sum;
  for (std::size_t i = 0; i < deltas.size(); ++i) {
    MldExpression row;  // δi − δ ≤ 0
    row.delta = {{deltas[i], 1.0}, {out, -1.0}};
    AddRow(name + ".ge" + std::to_string(i), row);
    sum.delta.emplace_back(deltas[i], -1.0);
  }
  sum.delta.emplace_back(out, 1.0);  // δ − Σ δi ≤ 0
  AddRow(name + ".le", sum);
  items_.push_back(Item{Kind::kOr, out, {}, {}, -1, deltas});
  return out;
}

int MldBuilder::AddNot(const std::string& name, int delta) {
  CheckBinary(delta, "NOT '" + name + "'");
  const int out = num_binaries();
  binary_names_.push_back(name);
  MldExpression row;  // δ + δ1 − 1 = 0
  row.delta = {{out, 1.0}, {delta, 1.0}};
  row.constant = -1.0;
  AddRow(name + ".le", row);
  AddRow(name + ".ge", (-1.0) * row);
  items_.push_back(Item{Kind::kNot, out, {}, {}, -1, {delta}});
  return out;
}

int MldBuilder::AddIfThenElse(const std::string& name, int delta, const MldExpression& f1,
                              const MldExpression& f2) {
  const std::string item = "IF-THEN-ELSE '" + name + "'";
  CheckBinary(delta, item);
  CheckExpression(f1, item + " THEN", /*allow_delta=*/false, /*allow_z=*/true);
  CheckExpression(f2, item + " ELSE", /*allow_delta=*/false, /*allow_z=*/true);
  const MldExpression diff = f2 - f1;
  const Interval d = Range(diff, item);
  const Interval r1 = Range(f1, item);
  const Interval r2 = Range(f2, item);
  const int out = num_auxiliaries();
  aux_names_.push_back(name);
  aux_ranges_.push_back(Interval{std::min(r1.lower, r2.lower), std::max(r1.upper, r2.upper)});
  MldExpression z;
  z.z = {{out, 1.0}};
  MldExpression dl;
  dl.delta = {{delta, 1.0}};
  const auto constant = [](double c) {
    return MldExpression::Affine({}, {}, c);
  };
  // z − f1 ≤ D (1 − δ)
  big_ms_.push_back(BigMRecord{num_rows(), name, d.upper, true, diff});
  AddRow(name + ".then_le", z - f1 + d.upper * dl - constant(d.upper));
  // f1 − z ≤ −d̲ (1 − δ)
  big_ms_.push_back(BigMRecord{num_rows(), name, d.lower, false, diff});
  AddRow(name + ".then_ge", f1 - z - d.lower * dl + constant(d.lower));
  // z − f2 ≤ −d̲ δ
  big_ms_.push_back(BigMRecord{num_rows(), name, d.lower, false, diff});
  AddRow(name + ".else_le", z - f2 + d.lower * dl);
  // f2 − z ≤ D δ
  big_ms_.push_back(BigMRecord{num_rows(), name, d.upper, true, diff});
  AddRow(name + ".else_ge", f2 - z - d.upper * dl);
  items_.push_back(Item{Kind::kIfThenElse, out, f1, f2, delta, {}});
  return out;
}

void MldBuilder::AddImplication(const std::string& name, int delta, const MldExpression& f) {
  const std::string item = "implication '" + name + "'";
  CheckBinary(delta, item);
  CheckExpression(f, item, /*allow_delta=*/false, /*allow_z=*/true);
  const Interval range = Range(f, item);
  MldExpression d;
  d.delta = {{delta, 1.0}};
  big_ms_.push_back(BigMRecord{num_rows(), name, range.upper, true, f});
  AddRow(name, f + range.upper * d - MldExpression::Affine({}, {}, range.upper));
}

void MldBuilder::AddInequality(const std::string& name, const MldExpression& f) {
  CheckExpression(f, "inequality '" + name + "'", true, true);
  AddRow(name, f);
}

void MldBuilder::AddEquality(const std::string& name, const MldExpression& f) {
  CheckExpression(f, "equality '" + name + "'", true, true);
  AddRow(name + ".le", f);
  AddRow(name + ".ge", (-1.0) * f);
}

void MldBuilder::SetStateUpdate(int i, const MldExpression& e) {
  HMPC_THROW_UNLESS(0 <= i && i < num_states(),
                    "state index " + std::to_string(i) + " of " + std::to_string(num_states()));
  CheckExpression(e, "update of state '" + state_names_[i] + "'", true, true);
  HMPC_THROW_UNLESS(e.constant == 0.0, "update of state '" + state_names_[i] + "' has constant " +
                                           Number(e.constant) +
                                           "; the MLD form has none (put it in an auxiliary)");
  state_update_[static_cast<std::size_t>(i)] = e;
}

void MldBuilder::SetOutput(Eigen::MatrixXd C) {
  HMPC_THROW_UNLESS(
      C.cols() == num_states(),
      "C has " + std::to_string(C.cols()) + " columns; expected " + std::to_string(num_states()));
  C_ = std::move(C);
}

MldSystem MldBuilder::Build() const {
  const int nx = num_states(), nu = num_inputs(), nd = num_binaries(), nz = num_auxiliaries();
  const int ne = num_rows(), ny = static_cast<int>(C_.rows());
  MldSystem s;
  s.A = Eigen::MatrixXd::Zero(nx, nx);
  s.B1 = Eigen::MatrixXd::Zero(nx, nu);
  s.B2 = Eigen::MatrixXd::Zero(nx, nd);
  s.B3 = Eigen::MatrixXd::Zero(nx, nz);
  for (int i = 0; i < nx; ++i) {
    const MldExpression& e = state_update_[static_cast<std::size_t>(i)];
    if (e.x.size() > 0) s.A.row(i) = e.x.transpose();
    if (e.u.size() > 0) s.B1.row(i) = e.u.transpose();
    for (const auto& [j, c] : e.delta) s.B2(i, j) += c;
    for (const auto& [j, c] : e.z) s.B3(i, j) += c;
  }
  s.C = C_;
  s.D1 = Eigen::MatrixXd::Zero(ny, nu);
  s.D2 = Eigen::MatrixXd::Zero(ny, nd);
  s.D3 = Eigen::MatrixXd::Zero(ny, nz);
  // Row f ≤ 0 with f = fx·x + fu·u + fδ·δ + fz·z + c becomes
  //   fδ·δ + fz·z ≤ (−fu)·u + (−fx)·x + (−c).
  s.E1 = Eigen::MatrixXd::Zero(ne, nu);
  s.E2 = Eigen::MatrixXd::Zero(ne, nd);
  s.E3 = Eigen::MatrixXd::Zero(ne, nz);
  s.E4 = Eigen::MatrixXd::Zero(ne, nx);
  s.E5 = Eigen::VectorXd::Zero(ne);
  for (int r = 0; r < ne; ++r) {
    const MldExpression& f = rows_[static_cast<std::size_t>(r)].f;
    if (f.x.size() > 0) s.E4.row(r) = -f.x.transpose();
    if (f.u.size() > 0) s.E1.row(r) = -f.u.transpose();
    for (const auto& [j, c] : f.delta) s.E2(r, j) += c;
    for (const auto& [j, c] : f.z) s.E3(r, j) += c;
    s.E5[r] = -f.constant;
    s.row_names.push_back(rows_[static_cast<std::size_t>(r)].name);
  }
  s.state_names = state_names_;
  s.input_names = input_names_;
  s.binary_names = binary_names_;
  s.auxiliary_names = aux_names_;
  CheckShapes(s);
  return s;
}

double MldBuilder::Value(const MldExpression& f, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                         const Eigen::VectorXd& delta, const Eigen::VectorXd& z) const {
  double v = f.constant;
  if (f.x.size() > 0) v += f.x.dot(x);
  if (f.u.size() > 0) v += f.u.dot(u);
  for (const auto& [j, c] : f.delta) v += c * delta[j];
  for (const auto& [j, c] : f.z) v += c * z[j];
  return v;
}

MldEvaluation MldBuilder::Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  HMPC_THROW_UNLESS(x.size() == num_states() && u.size() == num_inputs(),
                    "x, u have sizes " + std::to_string(x.size()) + ", " +
                        std::to_string(u.size()) + "; expected " + std::to_string(num_states()) +
                        ", " + std::to_string(num_inputs()));
  MldEvaluation out;
  out.delta = Eigen::VectorXd::Zero(num_binaries());
  out.z = Eigen::VectorXd::Zero(num_auxiliaries());
  for (const Item& item : items_) {
    switch (item.kind) {
      case Kind::kFree:
        out.delta[item.output] = 0.0;
        break;
      case Kind::kProposition:
        out.delta[item.output] = Value(item.f1, x, u, out.delta, out.z) <= 0.0 ? 1.0 : 0.0;
        break;
      case Kind::kAnd: {
        bool all = true;
        for (const int d : item.operands) all = all && out.delta[d] == 1.0;
        out.delta[item.output] = all ? 1.0 : 0.0;
        break;
      }
      case Kind::kOr: {
        bool any = false;
        for (const int d : item.operands) any = any || out.delta[d] == 1.0;
        out.delta[item.output] = any ? 1.0 : 0.0;
        break;
      }
      case Kind::kNot:
        out.delta[item.output] = 1.0 - out.delta[item.operands[0]];
        break;
      case Kind::kIfThenElse:
        out.z[item.output] =
            Value(out.delta[item.condition] == 1.0 ? item.f1 : item.f2, x, u, out.delta, out.z);
        break;
    }
  }
  return out;
}

}  // namespace hmpc::mpc
