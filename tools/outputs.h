#pragma once

/// @file
/// The files `hmpc plan` writes: the result JSON of scenarios/FORMAT.md, the
/// trajectory CSV and the SVG plot, each written whole or not at all.

#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hmpc/mpc/miqp/bnb_types.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/scenarios/scenario.h"
#include "hmpc/tools/query/comparison.h"
#include "hmpc/tools/query/query.h"
#include "hmpc/tools/svg_plot.h"

namespace hmpc::tools {

/// The project's version, as CMake's project() gives it ("0.1.0").
[[nodiscard]] std::string_view Version();

/// The time now in UTC, ISO 8601 to the second ("2026-12-19T05:00:00Z").
[[nodiscard]] std::string UtcNow();

/// Adds hmpc_version (Version()) and created (UtcNow()) to a JSON object: every
/// JSON the tool writes carries them.
template <typename Json>
void Stamp(Json* object) {
  (*object)["hmpc_version"] = std::string(Version());
  (*object)["created"] = UtcNow();
}

/// guide.status of the result file: solved (a collision-free path to the goal),
/// approximate (a path toward it), unsolved (none within the limits) or error
/// (an invalid start or goal, or the planner failed); GuideStatus's own name is
/// guide.detail.
[[nodiscard]] std::string_view GuideOutcome(planning::GuideStatus status);

/// The result file's object (scenarios/FORMAT.md, "Result file"): stamped
/// (Stamp()), with per step t [s] and predicted_inputs (N rows of nu), and the
/// final distance_to_goal [m]. Non-finite
/// numbers (no objective, no bound) are written as null.
[[nodiscard]] nlohmann::json ResultJson(const scenarios::Scenario& scenario,
                                        const planning::GuidePath& guide,
                                        const query::LoopOutcome& outcome,
                                        mpc::WarmStartStrategy warm_start);

/// The largest flown value of every limit group's states, in the group's units
/// ({"velocity": [u, v, w], "attitude_deg": [θ, φ], ..., "speed": m/s}; null
/// for a state the model does not have).
[[nodiscard]] nlohmann::json MaxFlownJson(const scenarios::Scenario& scenario,
                                          const query::FlownPathCheck& flown);

/// One line on the flight: the maxima of MaxFlownJson() and how many samples
/// exceed the limits, or, without limits, which states leave the model's own
/// envelope (its default limits).
[[nodiscard]] std::string FlightSummary(const scenarios::Scenario& scenario,
                                        const query::FlownPathCheck& flown);

/// A step's anytime record (scenarios/FORMAT.md): first_incumbent_qp_solves,
/// first_incumbent_ms, first_incumbent_objective, qp_solves_to_gap_1pct (null
/// where there is none) and, with_trace, "trace": [[qp_solves, ms, incumbent
/// or null, bound or null], ...].
[[nodiscard]] nlohmann::json AnytimeJson(const mpc::BnbInfo& info, bool with_trace);

/// `hmpc solve --json`'s line for one solve of an MIQP file: status, objective
/// (null without a solution), bound, nodes, qp_solves, qp_iterations and
/// time_ms (the given time, e.g. a median over repeated solves).
[[nodiscard]] nlohmann::ordered_json SolveJson(const mpc::BnbResult& result, double time_ms);

/// One row per executed state: t, x, y, z, every state by name, then the input
/// applied from that state on (empty in the last row).
[[nodiscard]] std::string TrajectoryCsv(const scenarios::Scenario& scenario,
                                        const query::LoopOutcome& outcome);

/// What the SVG shows for this query.
[[nodiscard]] PlotData MakePlotData(const scenarios::Scenario& scenario,
                                    const planning::GuidePath& guide,
                                    const query::LoopOutcome& outcome);

/// The median of `values` (the mean of the middle two for an even count); 0 if empty.
[[nodiscard]] double Median(std::vector<double> values);
/// The largest of `values`; 0 if empty.
[[nodiscard]] double Max(const std::vector<double>& values);

/// std::nullopt if WriteOutput() can write to `path`; otherwise why not.
/// Checked before any work starts.
[[nodiscard]] std::optional<std::string> CheckWritable(const std::string& path);

/// Writes `content` to `path` whole, never destroying what the path names:
/// - "-" is standard output;
/// - a path to something that is not a regular file (a FIFO, a terminal, a
///   device such as /dev/null or /dev/stdout) is opened and written in place;
/// - a regular file, or a path where nothing is yet, gets a temporary file
///   next to it that is renamed over it, so that a reader never sees half a
///   file; a symbolic link is followed to its final target, which is the file
///   replaced (the link stays a link; a dangling link's target is created).
/// @throws std::runtime_error naming the path if it cannot be written.
void WriteOutput(const std::string& path, const std::string& content);

/// The comparison file's object (scenarios/FORMAT.md): scenario,
/// objectives_agree, strategies (each with its steps, anytime traces,
/// verification and totals) and budgets.
[[nodiscard]] nlohmann::json ComparisonJson(const scenarios::Scenario& scenario,
                                            const query::Comparison& comparison);

}  // namespace hmpc::tools
