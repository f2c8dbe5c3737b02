#pragma once

/// @file
/// Miqp to and from QPS: MPS with a quadratic objective section, the exchange
/// format of Gurobi, CPLEX, SCIP, HiGHS and the Maros-Meszaros QP set.
///
/// Conventions (shared by the writer and the reader):
///   objective  ½ xᵀ H x + fᵀ x + constant. QUADOBJ holds H (not ½H) as one
///              triangle: each diagonal entry once, each off-diagonal pair once
///              (the writer emits the lower triangle). QMATRIX holds all of H.
///              The objective row's RHS is −constant (MPS: the objective is
///              cᵀx − rhs_obj); the writer also prints the constant in a comment.
///   rows       lower ≤ a x ≤ upper: E (lower = upper), L (upper only), G (lower
///              only), N (neither: a free row; the first N row is the
///              objective), L + RANGES R = upper − lower (both finite).
///              RANGES sign rules: L: [rhs − |R|, rhs]; G: [rhs, rhs + |R|];
///              E: R > 0 → [rhs, rhs + R], R < 0 → [rhs + R, rhs].
///   integers   columns between MARKER 'INTORG' / 'INTEND' lines (or with a BV
///              bound) are integer. Only binaries are supported: their bounds
///              must be [0, 1], [0, 0] or [1, 1], written BV or FX.
///   bounds     default [0, +∞). UP, LO, FX, FR, MI, PL, BV. As CPLEX and HiGHS
///              do, UP < 0 on a column whose lower bound was not given sets the
///              lower bound to −∞.
/// The writer emits free MPS; the reader takes free or fixed MPS (fixed:
/// fields in columns 2-3, 5-12, 15-22, 25-36, 40-47, 50-61; names may hold
/// spaces).

#include <stdexcept>
#include <string>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {

/// A QPS text the reader does not accept. what() is "source:line: what is
/// wrong", e.g. "p.qps:12: section 'QCMATRIX' is not supported".
class QpsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which MPS dialect to read.
enum class MpsFormat {
  kFree,   ///< Whitespace-separated fields; names without spaces.
  kFixed,  ///< Fields at fixed columns (see the file comment).
};

/// The problem as free-format QPS text. Names come from the Miqp
/// (variable_names, row_names), with whitespace replaced by '_'; missing or
/// non-unique names fall back to x<i> / r<i> for all. The objective row is
/// "obj" (or "obj_" ... if a row already has that name).
/// @throws std::invalid_argument if CheckShapes() or FindDataError() fail.
[[nodiscard]] std::string WriteQps(const Miqp& problem, const std::string& name = "hmpc");

/// WriteQps() to a file. @throws std::runtime_error if it cannot be written.
void WriteQpsFile(const Miqp& problem, const std::string& path, const std::string& name = "hmpc");

/// Parses QPS text as a Miqp (see the file comment for the subset).
/// @param source names the text in messages (a path).
/// @throws QpsError "source:line: ..." for anything outside the subset
///         (unsupported sections or bound types, OBJSENSE MAX, integers that
///         are not binaries, unknown names, repeated entries, bad numbers).
[[nodiscard]] Miqp ReadQps(const std::string& text, const std::string& source,
                           MpsFormat format = MpsFormat::kFree);

/// Reads and parses a file. @throws QpsError (also if it cannot be read).
[[nodiscard]] Miqp ReadQpsFile(const std::string& path, MpsFormat format = MpsFormat::kFree);

}  // namespace hmpc::mpc
