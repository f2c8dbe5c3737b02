#pragma once

/// @file
/// The files `hmpc plan` writes: the result JSON of SCENARIO_FORMAT.md, the
/// trajectory CSV and the SVG plot, each written whole or not at all.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "planning/guide_path.h"
#include "scenarios/load_scenario.h"
#include "scenarios/scenario.h"
#include "tools/pipeline.h"
#include "tools/svg_plot.h"

namespace hmpc::tools {

/// The result file's object (SCENARIO_FORMAT.md, "Result file"). Non-finite
/// numbers (no objective, no bound) are written as null.
[[nodiscard]] nlohmann::json ResultJson(const scenarios::Scenario& scenario,
                                        const planning::GuidePath& guide,
                                        const LoopOutcome& outcome,
                                        mpc::WarmStartStrategy warm_start);

/// The largest flown value of every limit group's states, in the group's units
/// ({"velocity": [u, v, w], "attitude_deg": [θ, φ], ..., "speed": m/s}; null
/// for a state the model does not have).
[[nodiscard]] nlohmann::json MaxFlownJson(const scenarios::Scenario& scenario,
                                          const FlownPathCheck& flown);

/// One line on the flight: the maxima of MaxFlownJson() and how many samples
/// exceed the limits, or, without limits, which states leave the model's own
/// envelope (its default limits).
[[nodiscard]] std::string FlightSummary(const scenarios::Scenario& scenario,
                                        const FlownPathCheck& flown);

/// A step's anytime record (SCENARIO_FORMAT.md): first_incumbent_qp_solves,
/// first_incumbent_ms, first_incumbent_objective, qp_solves_to_gap_1pct (null
/// where there is none) and, with_trace, "trace": [[qp_solves, ms, incumbent
/// or null, bound or null], ...].
[[nodiscard]] nlohmann::json AnytimeJson(const mpc::BnbInfo& info, bool with_trace);

/// One row per executed state: t, x, y, z, every state by name, then the input
/// applied from that state on (empty in the last row).
[[nodiscard]] std::string TrajectoryCsv(const scenarios::Scenario& scenario,
                                        const LoopOutcome& outcome);

/// What the SVG shows for this query.
[[nodiscard]] PlotData MakePlotData(const scenarios::Scenario& scenario,
                                    const planning::GuidePath& guide, const LoopOutcome& outcome);

/// The median of `values` (the mean of the middle two for an even count); 0 if empty.
[[nodiscard]] double Median(std::vector<double> values);
/// The largest of `values`; 0 if empty.
[[nodiscard]] double Max(const std::vector<double>& values);

/// std::nullopt if a file can be created at `path` (its directory exists and
/// is writable); otherwise why not. Checked before any work starts.
[[nodiscard]] std::optional<std::string> CheckWritable(const std::string& path);

/// Writes `content` to a temporary file next to `path` and renames it over
/// `path`, so that a reader never sees half a file.
/// @throws std::runtime_error naming the path if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace hmpc::tools
