#pragma once

/// @file
/// Linear time-invariant plant models and their zero-order-hold discretization.
///
/// Continuous:  ẋ = Ac x + Bc u        Discrete:  x[k+1] = Ad x[k] + Bd u[k]
/// Output (position): p = C x.
///
/// Zero-order hold at sample time Ts: with M = [[Ac, Bc], [0, 0]] · Ts,
///   expm(M) = [[Ad, Bd], [0, I]],  i.e.  Ad = e^{Ac Ts},  Bd = ∫₀^Ts e^{Ac s} ds · Bc.

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/state_limits.h"

namespace hmpc::mpc {

/// A model file or text that does not describe a valid model. what() names the
/// source, the key and the rule, e.g. "m.json: Bc: has 13 rows; expected 14 (rows of Ac)".
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A linear model as read from a file: continuous (Ac, Bc) or discrete (Ad, Bd at Ts).
struct LinearModel {
  std::vector<std::string> state_names;  ///< nx names.
  std::vector<std::string> input_names;  ///< nu names.
  bool is_continuous = true;             ///< true: A, B are Ac, Bc; false: Ad, Bd at Ts.
  Eigen::MatrixXd A;                     ///< nx×nx.
  Eigen::MatrixXd B;                     ///< nx×nu.
  Eigen::MatrixXd C;                     ///< 3×nx: position output.
  double Ts = 0.0;                       ///< Sample time of a discrete model [s]; 0 if continuous.
  /// The units of the states and inputs, for people ("m/s", "rad", "model unit");
  /// nx and nu entries, "" where the file says nothing.
  std::vector<std::string> state_units;
  std::vector<std::string> input_units;
  /// The envelope the model is valid in (state_limits.h), as the file's "limits"
  /// gives it; a scenario uses it unless it says otherwise. Empty: none.
  LimitValues default_limits;

  [[nodiscard]] int num_states() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(B.cols()); }
};

/// The discrete model the MPC uses.
struct DiscreteModel {
  std::vector<std::string> state_names;
  std::vector<std::string> input_names;
  Eigen::MatrixXd Ad;  ///< nx×nx.
  Eigen::MatrixXd Bd;  ///< nx×nu.
  Eigen::MatrixXd C;   ///< 3×nx.
  double Ts = 0.0;     ///< [s], > 0.

  [[nodiscard]] int num_states() const { return static_cast<int>(Ad.rows()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(Bd.cols()); }
};

/// Parses a model from JSON text. Keys: "Ac" and "Bc" (continuous) or "Ad", "Bd"
/// and "Ts" (discrete), exactly one pair; optional "state_names", "input_names"
/// (default x0.., u0..), "state_units", "input_units" (strings, default ""),
/// "C" (default [I3 0]) and "limits" (an object of state_limits.h groups, e.g.
/// {"velocity": [5, 5, 3]}); other keys (provenance, notes) are ignored.
/// Matrices are arrays of rows.
/// @param source names the text in messages (a file path, or "r50").
/// @throws ModelError naming source, key and rule for malformed JSON, a missing
///         pair, ragged or mis-sized matrices, non-finite entries, fewer than 3
///         states, a bad Ts, or "limits" that MakeStateLimits() rejects.
[[nodiscard]] LinearModel ParseModelJson(const std::string& text, const std::string& source);

/// Reads and parses a model file. @throws ModelError (also if it cannot be read).
[[nodiscard]] LinearModel LoadModelFile(const std::string& path);

/// Ids of the models compiled into the library: {"r50"}.
[[nodiscard]] std::vector<std::string> BuiltinModelIds();

/// A built-in model by id ("r50": the Yamaha R-50 of the seed, Appendix 3, with
/// the corrected Bc(w, δcoll) = −122.86).
/// @throws ModelError for an unknown id.
[[nodiscard]] LinearModel BuiltinModel(const std::string& id);

/// A built-in id, or else a file path.
/// @throws ModelError as BuiltinModel() or LoadModelFile().
[[nodiscard]] LinearModel LoadModel(const std::string& id_or_path);

/// Zero-order-hold discretization of (Ac, Bc) at Ts by the matrix exponential
/// of [[Ac, Bc], [0, 0]]·Ts (see the file comment). Returns {Ad, Bd}.
/// @throws std::invalid_argument unless Ac is square, Bc has as many rows, both
///         finite, and Ts is finite and > 0.
[[nodiscard]] std::pair<Eigen::MatrixXd, Eigen::MatrixXd> DiscretizeZoh(const Eigen::MatrixXd& Ac,
                                                                        const Eigen::MatrixXd& Bc,
                                                                        double Ts);

/// The model at sample time Ts: ZOH of a continuous model, or a discrete model
/// as it is when Ts equals its own (to 1e-12 relative).
/// @throws ModelError for a discrete model at another Ts, or Ts not finite > 0.
[[nodiscard]] DiscreteModel Discretize(const LinearModel& model, double Ts);

}  // namespace hmpc::mpc
