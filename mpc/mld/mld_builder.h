#pragma once

/// @file
/// From logic to MLD form, as HYSDEL does (Torrisi & Bemporad, "HYSDEL - a tool
/// for generating computational hybrid models", IEEE TCST 12(2), 2004; the
/// translations are those of Bemporad & Morari 1999, Section 2). The facts
/// carry over; the code is ours.
///
/// Every item below adds binaries δ, auxiliaries z and rows of
///   E2 δ + E3 z ≤ E1 u + E4 x + E5            (see mpc/mld/mld_system.h)
/// Write f(w) for an affine expression of w = (x, u, δ, z), and let
///   M = max f  and  m = min f  over the bounds
/// computed by interval arithmetic: Σ over the terms of max/min(coef·lower,
/// coef·upper), with δ ∈ [0, 1] and every z within the interval of its
/// definition. For an affine f over a box this is exact: M and m are attained
/// at a corner of the bounds, so every big-M below is the largest violation the
/// bounds allow (tight) and no point within the bounds is cut off (valid).
///
/// | item                                 | variables | rows                                 |
/// |--------------------------------------|-----------|--------------------------------------|
/// | δ ↔ [f ≤ 0]         (AddProposition) | δ         | f ≤ M (1 − δ);  f ≥ ε + (m − ε) δ    |
/// | δ = δ1 ∧ … ∧ δn     (AddAnd)         | δ         | δ ≤ δi (n rows);  δ ≥ Σ δi − (n − 1) |
/// | δ = δ1 ∨ … ∨ δn     (AddOr)          | δ         | δ ≥ δi (n rows);  δ ≤ Σ δi           |
/// | δ = ¬δ1             (AddNot)         | δ         | δ + δ1 = 1 (2 rows)                  |
/// | z = IF δ THEN f1 ELSE f2             | z         | with d = f2 − f1, D = max d,         |
/// |                     (AddIfThenElse)  |           | d̲ = min d:                           |
/// |                                      |           | z − f1 ≤ D (1 − δ);                  |
/// |                                      |           | f1 − z ≤ −d̲ (1 − δ);                 |
/// |                                      |           | z − f2 ≤ −d̲ δ;  f2 − z ≤ D δ         |
/// | δ = 1 → f ≤ 0       (AddImplication) | -         | f ≤ M (1 − δ)                        |
/// | f ≤ 0 / f = 0  (AddInequality/Eq)    | -         | 1 / 2 rows                           |
///
/// ε > 0 replaces the strict f > 0 of δ = 0: points with 0 < f < ε fit neither
/// value of δ (HYSDEL's ε has the same effect). It is MldBuilder's `epsilon`,
/// in the units of f.
///
/// The IF-THEN-ELSE rows bound the difference f2 − f1 as one affine function,
/// which is tighter than bounding f1 and f2 separately (Bemporad & Morari use
/// max f2 − min f1); both are valid.
///
/// Bounds are required only where a big-M needs them: a term with a non-zero
/// coefficient on a variable with an infinite bound throws
/// std::invalid_argument naming the variable (state/input name) and the item.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/mld/mld_system.h"

namespace hmpc::mpc {

/// A closed interval [lower, upper]; an end may be ±∞.
struct Interval {
  double lower = 0.0;
  double upper = 0.0;
};

/// An affine expression over the MLD's variables:
///   x·x + u·u + Σ coef·δ[index] + Σ coef·z[index] + constant.
/// `x` and `u` are empty (zero) or of size nx and nu.
struct MldExpression {
  Eigen::VectorXd x;                          ///< nx coefficients, or empty.
  Eigen::VectorXd u;                          ///< nu coefficients, or empty.
  std::vector<std::pair<int, double>> delta;  ///< (binary index, coefficient).
  std::vector<std::pair<int, double>> z;      ///< (auxiliary index, coefficient).
  double constant = 0.0;

  /// a·x + b·u + c (either of a, b may be empty = zero).
  [[nodiscard]] static MldExpression Affine(Eigen::VectorXd a, Eigen::VectorXd b, double c);
  /// The single state x[i] (of nx states).
  [[nodiscard]] static MldExpression State(int nx, int i);
};

/// Values of δ and z consistent with the logic at (x, u) (MldBuilder::Evaluate()).
struct MldEvaluation {
  Eigen::VectorXd delta;  ///< nδ values in {0, 1}.
  Eigen::VectorXd z;      ///< nz values.
};

/// One big-M constant, recorded for audits and tests ("where does this M come from?").
struct BigMRecord {
  int row = 0;             ///< Row of E5 whose coefficient it is.
  std::string item;        ///< The item that produced it (proposition or auxiliary name).
  double value = 0.0;      ///< The constant (M, m or D, d̲ of the file comment).
  bool is_max = true;      ///< true: value = max of `function`; false: its min.
  MldExpression function;  ///< The affine function bounded (f, or f2 − f1).
};

/// Builds an MldSystem item by item (see the file comment for the rows).
/// Not thread-safe; cheap to copy.
class MldBuilder {
 public:
  /// @param x_lower, x_upper state bounds (nx each; ±∞ allowed where no big-M needs them).
  /// @param u_lower, u_upper input bounds (nu each; same rule).
  /// @param epsilon ε of the propositions' "f > 0" side, > 0, in the units of f.
  /// @throws std::invalid_argument on sizes that disagree with the names, a NaN
  ///         bound, lower > upper, or epsilon not > 0.
  MldBuilder(std::vector<std::string> state_names, std::vector<std::string> input_names,
             Eigen::VectorXd x_lower, Eigen::VectorXd x_upper, Eigen::VectorXd u_lower,
             Eigen::VectorXd u_upper, double epsilon = 1e-6);

  /// δ ↔ [f ≤ 0]; f must not involve z or δ. Returns the new binary's index.
  /// @throws std::invalid_argument if a needed bound is infinite (names it).
  int AddProposition(const std::string& name, const MldExpression& f);
  /// A decision binary that no logic defines (the avoid encoding's face choices):
  /// only the rows added later constrain it. Evaluate() reports it as 0.
  int AddFreeBinary(const std::string& name);
  /// δ = AND of `deltas` (≥ 1 existing binaries). Returns its index.
  int AddAnd(const std::string& name, const std::vector<int>& deltas);
  /// δ = OR of `deltas` (≥ 1 existing binaries). Returns its index.
  int AddOr(const std::string& name, const std::vector<int>& deltas);
  /// δ = NOT `delta`. Returns its index.
  int AddNot(const std::string& name, int delta);
  /// z = IF δ THEN f1 ELSE f2, with f1, f2 over x, u and earlier z (not δ).
  /// Returns the new auxiliary's index; its interval is the hull of f1's and f2's.
  int AddIfThenElse(const std::string& name, int delta, const MldExpression& f1,
                    const MldExpression& f2);
  /// δ = 1 → f ≤ 0 (one big-M row, M = max f).
  void AddImplication(const std::string& name, int delta, const MldExpression& f);
  /// f ≤ 0, over any of x, u, δ, z.
  void AddInequality(const std::string& name, const MldExpression& f);
  /// f = 0 (two rows).
  void AddEquality(const std::string& name, const MldExpression& f);

  /// x+[i] = e (a linear expression: constant 0). States never set evolve as x+[i] = 0.
  /// @throws std::invalid_argument if i is out of range or e has a constant.
  void SetStateUpdate(int i, const MldExpression& e);
  /// y = C x (D1, D2, D3 zero). Default: no outputs.
  void SetOutput(Eigen::MatrixXd C);

  /// The MLD of everything added so far. Passes CheckShapes().
  [[nodiscard]] MldSystem Build() const;

  /// The δ and z that the logic assigns at (x, u): propositions true iff f ≤ 0,
  /// then the connectives and IF-THEN-ELSE in the order they were added.
  /// @throws std::invalid_argument on sizes other than nx, nu.
  [[nodiscard]] MldEvaluation Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;

  /// max/min of f over the bounds (interval arithmetic, see the file comment).
  /// @throws std::invalid_argument if f needs an infinite bound; `item` names the
  ///         use in the message.
  [[nodiscard]] Interval Range(const MldExpression& f, const std::string& item) const;

  [[nodiscard]] int num_states() const { return static_cast<int>(state_names_.size()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(input_names_.size()); }
  [[nodiscard]] int num_binaries() const { return static_cast<int>(binary_names_.size()); }
  [[nodiscard]] int num_auxiliaries() const { return static_cast<int>(aux_names_.size()); }
  [[nodiscard]] int num_rows() const { return static_cast<int>(rows_.size()); }
  [[nodiscard]] double epsilon() const { return epsilon_; }
  [[nodiscard]] const std::vector<BigMRecord>& big_ms() const { return big_ms_; }
  [[nodiscard]] const std::vector<std::string>& binary_names() const { return binary_names_; }
  [[nodiscard]] const std::vector<std::string>& auxiliary_names() const { return aux_names_; }
  /// Interval of auxiliary j (the hull of its two branches).
  [[nodiscard]] const Interval& auxiliary_range(int j) const { return aux_ranges_.at(j); }

 private:
  enum class Kind { kFree, kProposition, kAnd, kOr, kNot, kIfThenElse };
  struct Item {
    Kind kind;
    int output;                 // index of the δ or z it defines
    MldExpression f1, f2;       // proposition f; IF-THEN-ELSE branches
    int condition = -1;         // IF-THEN-ELSE δ
    std::vector<int> operands;  // connectives
  };
  struct Row {  // f ≤ 0 over (x, u, δ, z)
    std::string name;
    MldExpression f;
  };

  void CheckExpression(const MldExpression& f, const std::string& item, bool allow_delta,
                       bool allow_z) const;
  void CheckBinary(int delta, const std::string& item) const;
  void AddRow(std::string name, MldExpression f);
  double Value(const MldExpression& f, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
               const Eigen::VectorXd& delta, const Eigen::VectorXd& z) const;

  std::vector<std::string> state_names_, input_names_;
  Eigen::VectorXd x_lower_, x_upper_, u_lower_, u_upper_;
  double epsilon_;
  std::vector<std::string> binary_names_, aux_names_;
  std::vector<Interval> aux_ranges_;
  std::vector<Item> items_;
  std::vector<Row> rows_;
  std::vector<BigMRecord> big_ms_;
  std::vector<MldExpression> state_update_;
  Eigen::MatrixXd C_;
};

/// a·x + b·u + c + ... helpers for building expressions.
[[nodiscard]] MldExpression operator+(MldExpression a, const MldExpression& b);
[[nodiscard]] MldExpression operator-(MldExpression a, const MldExpression& b);
[[nodiscard]] MldExpression operator*(double s, MldExpression a);

}  // namespace hmpc::mpc
