#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

namespace hmpc::planning {

/// The OMPL planner behind GuidePathPlanner. RRT-Connect stops at its first
/// solution; the asymptotically optimal ones (all others) keep improving the
/// path length until the iteration or time limit.
enum class GuideAlgorithm {
  kRrtConnect,       ///< "rrtconnect": bidirectional RRT, first solution. The default.
  kRrtStar,          ///< "rrtstar": RRT*.
  kPrmStar,          ///< "prmstar": PRM*. Not reproducible: OMPL grows and expands its
                     ///< roadmap in wall-clock slices and checks for a solution in a second
                     ///< thread, so the same seed can give a different roadmap.
  kBitStar,          ///< "bitstar": batch informed trees (BIT*).
  kInformedRrtStar,  ///< "informedrrtstar": informed RRT*.
};

/// The scenario-file spelling, e.g. "rrtconnect" (scenarios/FORMAT.md, planner.algorithm).
[[nodiscard]] std::string_view ToString(GuideAlgorithm algorithm);
std::ostream& operator<<(std::ostream& out, GuideAlgorithm algorithm);
/// Inverse of ToString(); std::nullopt for any other text (case-sensitive).
[[nodiscard]] std::optional<GuideAlgorithm> ParseGuideAlgorithm(std::string_view name);

/// Knobs of GuidePathPlanner. The planner stops at the first of: a solution
/// (RRT-Connect only), the iteration limit, time_limit_s.
///
/// Reproducibility: with the same settings, world, start and goal, Plan()
/// returns the same path, in the same process or another, as long as the
/// iteration limit or the first solution stops the planner before the time
/// limit does (GuidePath::time_limit_reached is false) and the algorithm is not
/// kPrmStar. Hence an iteration limit by default: the time limit is a safety
/// net, not the intended stop.
struct GuideSettings {
  GuideAlgorithm algorithm = GuideAlgorithm::kRrtConnect;
  double time_limit_s = 1.0;        ///< Wall-clock budget of the planner [s]; finite and > 0.
  std::int64_t max_iterations = 0;  ///< Planner iterations (evaluations of OMPL's termination
                                    ///< condition, about one per iteration); >= 0. 0: the
                                    ///< algorithm's default, see EffectiveMaxIterations().
  std::uint32_t seed = 1;           ///< OMPL's random seed, set before every Plan(); > 0 (OMPL
                                    ///< rejects 0).
  bool simplify = true;             ///< Shortcut the path (every shortcut is checked exactly).
  double range_m = 0.0;         ///< Longest tree edge for RRT-Connect, RRT* and informed RRT* [m];
                                ///< 0 = OMPL's default (a fifth of the workspace diagonal). Finite
                                ///< and >= 0. Ignored by PRM* and BIT*.
  double robot_radius_m = 0.0;  ///< Radius of the sphere that must stay clear of the boxes
                                ///< [m]; finite and >= 0. 0: a point (the boxes are inflated
                                ///< by the scenario's clearance instead).
  /// Plans from the seeds seed, seed + 1, ..., seed + attempts − 1 (skipping 0)
  /// and keeps the path of least cost (GuideCost(); ties: the first); >= 1.
  /// RRT-Connect's first solutions differ from seed to seed by a fifth in
  /// length on the suite, so a few attempts give most of an optimizing
  /// planner's path at a few times one attempt's time. The time limit bounds
  /// all attempts together: those that it leaves no time for are not run.
  int attempts = 1;
  /// The cost of a path: its flight time Σ max_a |Δ_a| / v_a at these per-axis
  /// speeds [m/s] (each segment flown at the fastest its speed limits allow,
  /// as the closed loop's progress reference does); its length where every
  /// speed is +inf (the default). Each > 0, +inf allowed.
  std::array<double, 3> axis_speed_m_s = {std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity()};
  int tauten_sweeps = 100;  ///< Sweeps of the tautening pass that follows simplification
                            ///< (GuidePathPlanner); >= 0. 0: no tautening. Ignored when
                            ///< simplify is false. The pass may stop earlier: see
                            ///< GuidePathPlanner on when it converges.

  /// max_iterations if > 0, else a default per algorithm, chosen so that the
  /// default time limit of 1 s is not reached on the scenario suite (an
  /// iteration means different work for each planner): RRT-Connect 100000 (it
  /// stops at its first solution long before), RRT* 2000, PRM* 5000, BIT* 10000,
  /// informed RRT* 2000.
  [[nodiscard]] std::int64_t EffectiveMaxIterations() const;

  /// std::nullopt if every field is in range; otherwise a message naming the
  /// first bad field, its value, and the rule it breaks, e.g.
  /// "GuideSettings::time_limit_s = 0; must be finite and > 0".
  [[nodiscard]] std::optional<std::string> Validate() const;
};

}  // namespace hmpc::planning
