#pragma once

/// @file
/// The pieces BuildHybridMpcProblem() (hybrid_mpc_problem.h) builds one step's
/// MIQP from, shared by the two encodings: the step's predictions and cost
/// (Build), the rows as they are written (Rows), the flown path's points, and
/// the rows that hold whatever the binaries. Each encoding adds its own rows:
/// SetUpAvoid() and FillAvoid() (avoid_rows.cc), BuildPaper() (paper_rows.cc).
/// Internal: for mpc/ alone.

#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/hybrid_mpc_problem.h"

namespace hmpc::mpc::internal {

// The pieces of one step's problem that both formulations share, built by
// BuildHybridMpcProblem() and handed to the formulation's rows.
struct Build {
  const HybridMpcSpec& spec;
  const Eigen::VectorXd& x0;
  HybridMpcProblem& P;
  int nx, nu, N, n;
  int cols;  // leading columns of w where the state maps can be non-zero
  std::array<int, 3> position;
  Eigen::VectorXd x_lower, x_upper;  // over w
  std::vector<std::string> names;    // over w
  Eigen::MatrixXd H;                 // cols × cols (paper: n × n)
  Eigen::VectorXd f;                 // cols
  double constant = 0.0;
  bool with_miqp = true;  // the Miqp, its names and the groups' half-spaces too
  // False: only what x0 moves is (re)computed: the state offsets, not the maps;
  // the cost's f and constant, not H (HybridMpcBuilder's later steps).
  bool structure = true;

  // The encoding's options (for the builder of that encoding alone).
  [[nodiscard]] const AvoidEncoding& avoid() const { return *spec.avoid(); }
  [[nodiscard]] const PaperEncoding& paper() const { return *spec.paper(); }

  [[nodiscard]] auto S(int k) const {
    return P.state_maps[static_cast<std::size_t>(k)].leftCols(cols);
  }
  [[nodiscard]] const Eigen::VectorXd& c(int k) const {
    return P.state_offsets[static_cast<std::size_t>(k)];
  }
};

// Rows of a QP as they are made: their leading coefficients (over w's first
// `width` entries; the rest 0) written into one column-major block, sized for
// `capacity` rows (doubled if more come), so that a row costs no allocation of
// its own and a block filled exactly is moved out, not copied; names only if
// asked.
class Rows {
 public:
  Rows(int width, bool named, int capacity = 16) : a_(std::max(capacity, 1), width), named_(named) {
    lower_.reserve(static_cast<std::size_t>(capacity));
    upper_.reserve(static_cast<std::size_t>(capacity));
  }

  template <typename Row>
  void Add(const Row& leading, double lo, double up, const std::string& name = {}) {
    if (size_ == a_.rows()) a_.conservativeResize(2 * size_, Eigen::NoChange);
    a_.row(size_++) = leading;
    lower_.push_back(lo);
    upper_.push_back(up);
    if (named_) names_.push_back(name);
  }
  [[nodiscard]] bool named() const { return named_; }
  [[nodiscard]] int size() const { return size_; }
  // The rows as a matrix; the block is moved out when it holds exactly them.
  [[nodiscard]] Eigen::MatrixXd TakeA() {
    if (a_.rows() != size_) a_.conservativeResize(size_, Eigen::NoChange);
    return std::move(a_);
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> lower() const {
    return {lower_.data(), static_cast<Eigen::Index>(lower_.size())};
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> upper() const {
    return {upper_.data(), static_cast<Eigen::Index>(upper_.size())};
  }
  [[nodiscard]] std::vector<std::string>& names() { return names_; }

 private:
  Eigen::MatrixXd a_;
  int size_ = 0;
  std::vector<double> lower_, upper_;
  std::vector<std::string> names_;
  bool named_;
};

// The points x_{k,i} of every sample (kFlownPath), affine in w; i = 0 is x_k and
// i = q is x_{k+1}. The offsets of all of them are kept (nx each); a map is
// formed when asked (nx × cols), so that the points cost no more memory than
// the rows written from them.
struct PathPoints {
  int per_sample = 0;  // q + 1
  int nx = 0;
  Eigen::VectorXd offsets;  // N (q + 1) nx

  [[nodiscard]] auto StateOffset(int k, int i) const {
    return offsets.segment((k * per_sample + i) * nx, nx);
  }
  // The map of point (k, i) into *map (sized nx × cols).
  void StateMap(const Build& b, int k, int i, Eigen::MatrixXd* map) const {
    if (i == 0 || i == per_sample - 1) {
      *map = b.S(k + (i == 0 ? 0 : 1));
      return;
    }
    const PathPointMaps& path = b.avoid().path;
    map->noalias() = path.Phi[static_cast<std::size_t>(i - 1)] * b.S(k);
    map->middleCols(b.P.index.Input(k, 0), b.nu) += path.Gamma[static_cast<std::size_t>(i - 1)];
  }
};

// Where AddBaseRows() put the workspace rows: per point, the base row of each
// axis (−1: none; p_0 is a constant).
struct WorkspaceRows {
  std::vector<std::array<int, 3>> at_sample;  // x_k, k = 0..N
  std::vector<std::array<int, 3>> at_point;   // path point (k, i) at k (q + 1) + i
  int per_sample = 0;                         // q + 1 (path-safe)

  // The rows of point e of the group at step k (DisjunctionFace::half_spaces).
  [[nodiscard]] const std::array<int, 3>& OfGroupPoint(bool on_flown_path, int k, int e) const {
    if (!on_flown_path) return at_sample[static_cast<std::size_t>(k + e)];
    if (e == 0 || e == per_sample - 1) {
      return at_sample[static_cast<std::size_t>(k + (e == 0 ? 0 : 1))];
    }
    return at_point[static_cast<std::size_t>(k * per_sample + e)];
  }
};

// The face rows as they are made (DisjunctiveQp's face_row, face_sign,
// face_upper, face_big_m) and, with the Miqp, their names; kept from step to
// step by HybridMpcBuilder, so that their capacity is reused.
struct FaceRows {
  // Empty, capacity kept; names made iff with_names.
  void Clear(bool with_names) {
    named = with_names;
    row.clear();
    sign.clear();
    upper.clear();
    big_m.clear();
    names.clear();
  }
  [[nodiscard]] int size() const { return static_cast<int>(row.size()); }

  bool named = false;
  std::vector<int> row;
  std::vector<double> sign, upper, big_m;
  std::vector<std::string> names;
};

// The points of every sample (kFlownPath; empty otherwise), their offsets kept.
PathPoints MakePathPoints(const Build& b);

// The base rows AddBaseRows() writes (its capacity, exact for the avoid
// formulation).
int NumBaseRows(const Build& b);

// The margins of sample k's points (zero, `none`, without path points).
const Eigen::VectorXd& SampleMargin(const Build& b, const Eigen::VectorXd& none, int k);

// The rows that hold whatever the binaries: workspace and limits at p_1..p_N
// (and at the path points between), and the terminal equality; over w's
// leading `cols` entries. The workspace rows' places go to `workspace_rows`.
void AddBaseRows(const Build& b, const PathPoints& points, Rows* rows,
                 WorkspaceRows* workspace_rows);

// The bounds of AddBaseRows()'s rows alone (lower and upper sized to them), for
// b's x0: all of those rows that x0 moves (HybridMpcBuilder).
void BaseRowBounds(const Build& b, const PathPoints& points, Eigen::VectorXd* lower,
                   Eigen::VectorXd* upper);

// The avoid formulation as a DisjunctiveQp, in two parts (avoid_rows.cc).
// SetUpAvoid(): what x0 does not move: the variables, H (moved out of b), the
// base rows' coefficients (with their bounds for b's x0), where the workspace
// rows are, and the base rows' names (with_miqp).
void SetUpAvoid(Build* b, WorkspaceRows* workspace_rows, std::vector<std::string>* base_names);
// FillAvoid(): what x0 moves, on a problem SetUpAvoid() set up for the same
// structure: f (moved out of b) and the constant, the base rows' bounds, the
// face rows, the groups (with their richer view) and the binaries' bounds; and
// (with_miqp) the big-M Miqp, from the base rows' names. The face rows are
// made in *scratch (its capacity reused) if given.
void FillAvoid(Build* b, const WorkspaceRows& workspace_rows, std::vector<std::string> base_names,
               FaceRows* scratch = nullptr);

// The paper formulation's rows: the MLD's (or the never-trapped MLD's) rows on
// every step and the state-bound rows, on top of the base rows; a dense Miqp
// (paper_rows.cc).
void BuildPaper(Build* b);

}  // namespace hmpc::mpc::internal
