#include "hmpc/tools/outputs.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "hmpc/mpc/flown_path.h"

#include <unistd.h>

namespace hmpc::tools {
namespace {

using nlohmann::json;

json Number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json Vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(Number(v[i]));
  return out;
}

json Points(const std::vector<Eigen::Vector3d>& points) {
  json out = json::array();
  for (const Eigen::Vector3d& p : points) out.push_back(Vector(p));
  return out;
}

json Names(const std::vector<std::string>& names) {
  json out = json::array();
  for (const std::string& name : names) out.push_back(name);
  return out;
}

}  // namespace

std::string_view Version() {
  return HMPC_VERSION;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string_view GuideOutcome(planning::GuideStatus status) {
  switch (status) {
    case planning::GuideStatus::kFound:
      return "solved";
    case planning::GuideStatus::kApproximate:
      return "approximate";
    case planning::GuideStatus::kNotSolved:
    case planning::GuideStatus::kNotFound:
      return "unsolved";
    case planning::GuideStatus::kInvalidStart:
    case planning::GuideStatus::kInvalidGoal:
    case planning::GuideStatus::kPlannerError:
      break;
  }
  return "error";
}

json MaxFlownJson(const scenarios::Scenario& scenario, const query::FlownPathCheck& flown) {
  json out = json::object();
  const std::vector<std::string>& names = scenario.model.state_names;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    json values = json::array();
    bool any = false;
    for (const char* state : group.states) {
      const auto it = std::find(names.begin(), names.end(), state);
      if (it == names.end()) {
        values.push_back(nullptr);
        continue;
      }
      any = true;
      values.push_back(flown.max_abs_state[it - names.begin()] / group.to_model_units);
    }
    out[group.key] = any ? values : json(nullptr);
  }
  out["speed"] = flown.max_speed;
  return out;
}

std::string FlightSummary(const scenarios::Scenario& scenario, const query::FlownPathCheck& flown) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  const std::vector<std::string>& names = scenario.model.state_names;
  out << "flight: max speed " << flown.max_speed << " m/s";
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    std::string values;
    for (const char* state : group.states) {
      const auto it = std::find(names.begin(), names.end(), state);
      if (it == names.end()) continue;
      std::ostringstream value;
      value.setf(std::ios::fixed);
      value.precision(1);
      value << (values.empty() ? "" : " ") << state << " "
            << flown.max_abs_state[it - names.begin()] / group.to_model_units;
      values += value.str();
    }
    if (!values.empty()) out << ", " << group.key << " " << values;
  }
  // Against the limits in force, or against the model's envelope when there are none.
  const mpc::StateLimits envelope = mpc::MakeStateLimits(names, scenario.model.default_limits);
  if (scenario.limits.state.num_limited() > 0) {
    out << "; " << flown.limit_violations << " samples exceed the limits";
  } else {
    out << "; no state limits";
    std::vector<std::string> outside;
    for (Eigen::Index i = 0; i < envelope.bound.size(); ++i) {
      if (envelope.IsLimited(static_cast<int>(i)) && flown.max_abs_state[i] > envelope.bound[i]) {
        outside.push_back(names[static_cast<std::size_t>(i)]);
      }
    }
    if (!outside.empty()) {
      out << " (outside the model's envelope on";
      for (const std::string& name : outside) out << " " << name;
      out << ": its linearization does not hold there)";
    }
  }
  if (!flown.available) out << "; the model is discrete: only the samples were checked";
  return out.str();
}

json ResultJson(const scenarios::Scenario& scenario, const planning::GuidePath& guide,
                const query::LoopOutcome& outcome, mpc::WarmStartStrategy warm_start) {
  const mpc::ClosedLoopResult& loop = outcome.loop;
  json result;
  Stamp(&result);
  result["scenario"] = scenario.name;
  result["status"] = std::string(mpc::ToString(loop.status));
  result["message"] = loop.message;
  result["config"] = json::parse(scenarios::ToJson(scenario, -1));
  result["guide"] = {{"planner", std::string(planning::ToString(scenario.planner.algorithm))},
                     {"solved", planning::HasSolution(guide.status)},
                     {"status", std::string(GuideOutcome(guide.status))},
                     {"detail", std::string(planning::ToString(guide.status))},
                     {"time_ms", 1e3 * guide.time_s},
                     {"length", guide.length_m},
                     {"attempts", guide.attempts},
                     {"seed", guide.seed},
                     {"waypoints", Points(guide.waypoints)}};
  json replans = json::array();
  for (const auto& [k, fresh] : outcome.replanned_guides) {
    replans.push_back({{"before_step", k},
                       {"status", std::string(GuideOutcome(fresh.status))},
                       {"detail", std::string(planning::ToString(fresh.status))},
                       {"time_ms", 1e3 * fresh.time_s},
                       {"length", fresh.length_m},
                       {"waypoints", Points(fresh.waypoints)}});
  }
  result["guide"]["replanned"] = std::move(replans);
  json steps = json::array();
  const query::FlownPathCheck& flown = outcome.flown;
  for (std::size_t i = 0; i < loop.steps.size(); ++i) {
    const mpc::StepReport& step = loop.steps[i];
    const bool flew = i < flown.step_depth.size();
    json predicted_inputs = json::array();
    const Eigen::Index nu = scenario.model.num_inputs();
    for (Eigen::Index j = 0; nu > 0 && j + nu <= step.plan_inputs.size(); j += nu) {
      predicted_inputs.push_back(Vector(step.plan_inputs.segment(j, nu)));
    }
    steps.push_back({{"k", step.k},
                     {"t", step.k * scenario.sample_time_s},
                     {"state", Vector(step.state)},
                     {"input", Vector(step.input)},
                     {"objective", Number(step.objective)},
                     {"bound", Number(step.info.lower_bound)},
                     {"gap", Number(step.info.gap)},
                     {"status", std::string(mpc::ToString(step.status))},
                     {"nodes", step.info.nodes_explored},
                     {"qp_solves", step.info.qp_solves},
                     {"qp_iterations", step.info.qp_iterations},
                     {"solve_time_ms", 1e3 * step.info.solve_time_s},
                     {"setup_ms", 1e3 * step.setup_time_s},
                     {"step_ms", 1e3 * step.step_time_s},
                     {"warm_start", std::string(mpc::ToString(warm_start))},
                     {"incumbent_from_warm_start", step.incumbent_from_warm_start},
                     {"fallback", step.fallback},
                     {"replanned", step.replanned},
                     {"off_guide_m", Number(step.off_guide_m)},
                     {"predicted_positions", Points(step.predicted_positions)},
                     {"predicted_inputs", std::move(predicted_inputs)},
                     {"path_depth", flew ? json(flown.step_depth[i]) : json(nullptr)},
                     {"limit_violations", flew ? Names(flown.step_violations[i]) : json::array()}});
    steps.back().update(AnytimeJson(step.info, /*with_trace=*/false));
  }
  result["steps"] = std::move(steps);
  json trajectory = json::array();
  for (std::size_t k = 0; k < outcome.executed.size(); ++k) {
    const Eigen::Vector3d& p = outcome.executed[k];
    trajectory.push_back({static_cast<double>(k) * scenario.sample_time_s, Number(p.x()),
                          Number(p.y()), Number(p.z())});
  }
  result["trajectory"] = std::move(trajectory);
  result["distance_to_goal"] = outcome.executed.empty()
                                   ? json(nullptr)
                                   : Number((outcome.executed.back() - scenario.goal.p_W).norm());
  const geometry::TrajectoryCheck& check = outcome.check;
  result["verification"] = {{"sample_collisions", check.sample_collisions},
                            {"segment_collisions", check.segment_collisions},
                            {"outside_workspace_samples", check.outside_workspace_samples},
                            {"min_clearance", Number(check.min_clearance)},
                            {"min_segment_clearance", Number(check.min_segment_clearance)},
                            {"flown_path_checked", flown.available},
                            {"path_collisions", flown.path_collisions},
                            {"path_outside_workspace", flown.path_outside_workspace},
                            {"min_path_clearance", Number(flown.min_path_clearance)},
                            {"limit_violations", flown.limit_violations},
                            {"max_chord_deviation", flown.max_chord_deviation},
                            {"max_flown", MaxFlownJson(scenario, flown)}};
  result["totals"] = {{"steps", loop.steps.size()},
                      {"nodes", loop.total_nodes},
                      {"qp_solves", loop.total_qp_solves},
                      {"qp_iterations", loop.total_qp_iterations},
                      {"solve_time_ms", 1e3 * loop.total_solve_time_s},
                      {"setup_ms", 1e3 * loop.total_setup_time_s},
                      {"prepare_ms", 1e3 * loop.prepare_time_s},
                      {"replans", loop.replans},
                      {"fallbacks", loop.fallbacks},
                      {"steps_at_limit", loop.steps_at_limit},
                      {"closed_loop_cost", Number(query::ClosedLoopCost(scenario, loop))}};
  return result;
}

json AnytimeJson(const mpc::BnbInfo& info, bool with_trace) {
  const auto count = [](int n) {
    return n >= 0 ? json(n) : json(nullptr);
  };
  json out = {{"first_incumbent_qp_solves", count(info.first_incumbent_qp_solves)},
              {"first_incumbent_ms", Number(1e3 * info.first_incumbent_s)},
              {"first_incumbent_objective", Number(info.first_incumbent_objective)},
              {"qp_solves_to_gap_1pct", count(info.qp_solves_to_gap_1pct)}};
  if (with_trace) {
    json trace = json::array();
    for (const mpc::BnbTraceEvent& event : info.trace) {
      trace.push_back(
          {event.qp_solves, 1e3 * event.time_s, Number(event.incumbent), Number(event.bound)});
    }
    out["trace"] = std::move(trace);
  }
  return out;
}

nlohmann::ordered_json SolveJson(const mpc::BnbResult& result, double time_ms) {
  const mpc::BnbInfo& info = result.info;
  nlohmann::ordered_json line = {
      {"status", std::string(mpc::ToString(result.status))},
      {"objective", mpc::HasSolution(result.status) ? Number(info.upper_bound) : json(nullptr)},
      {"bound", Number(info.lower_bound)},
      {"gap", Number(info.gap)},
      {"nodes", info.nodes_explored},
      {"qp_solves", info.qp_solves},
      {"qp_iterations", info.qp_iterations},
      {"time_ms", time_ms}};
  const json anytime = AnytimeJson(info, /*with_trace=*/false);
  for (const char* key : {"first_incumbent_qp_solves", "first_incumbent_ms",
                          "first_incumbent_objective", "qp_solves_to_gap_1pct"}) {
    line[key] = anytime.at(key);
  }
  line["binary_groups"] = info.binary_groups;
  line["cold_restarts"] = info.cold_restarts;
  if (!info.message.empty()) line["message"] = info.message;
  Stamp(&line);
  return line;
}

std::string TrajectoryCsv(const scenarios::Scenario& scenario, const query::LoopOutcome& outcome) {
  std::ostringstream csv;
  csv.precision(10);
  // Each column names its unit in brackets where the model gives one.
  const auto unit = [](const std::vector<std::string>& units, std::size_t i) {
    return i < units.size() && !units[i].empty() ? " [" + units[i] + "]" : std::string();
  };
  csv << "t [s],x [m],y [m],z [m]";
  for (std::size_t i = 0; i < scenario.model.state_names.size(); ++i) {
    csv << ",state_" << scenario.model.state_names[i] << unit(scenario.model.state_units, i);
  }
  for (std::size_t i = 0; i < scenario.model.input_names.size(); ++i) {
    csv << ",input_" << scenario.model.input_names[i] << unit(scenario.model.input_units, i);
  }
  csv << "\n";
  const std::vector<Eigen::VectorXd>& states = outcome.loop.states;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const Eigen::Vector3d& p = outcome.executed[k];
    csv << static_cast<double>(k) * scenario.sample_time_s << "," << p.x() << "," << p.y() << ","
        << p.z();
    for (Eigen::Index i = 0; i < states[k].size(); ++i) csv << "," << states[k][i];
    const bool has_input = k < outcome.loop.steps.size() && outcome.loop.steps[k].input.size() > 0;
    for (int i = 0; i < scenario.model.num_inputs(); ++i) {
      csv << ",";
      if (has_input) csv << outcome.loop.steps[k].input[i];
    }
    csv << "\n";
  }
  return csv.str();
}

PlotData MakePlotData(const scenarios::Scenario& scenario, const planning::GuidePath& guide,
                      const query::LoopOutcome& outcome) {
  PlotData data;
  std::ostringstream title;
  title << scenario.name << ": " << mpc::ToString(outcome.loop.status) << " in "
        << outcome.loop.steps.size() << " steps, "
        << (outcome.check.IsCollisionFree() && outcome.flown.path_collisions == 0 ? "collision-free"
                                                                                  : "COLLISIONS")
        << (outcome.flown.limit_violations == 0 ? "" : ", LIMITS EXCEEDED");
  data.title = title.str();
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    data.obstacles.push_back(obstacle.box);
    if (scenario.mpc.clearance_m > 0.0) {
      data.inflated.push_back(obstacle.box.Inflated(scenario.mpc.clearance_m));
    }
  }
  data.workspace = scenario.workspace;
  data.guide = guide.waypoints;
  data.executed = outcome.executed;
  const std::vector<mpc::StepReport>& steps = outcome.loop.steps;
  if (scenario.model.is_continuous && !steps.empty()) {
    // The held-input curve of every executed sample, at kPoints points per sample.
    constexpr int kPoints = 16;
    const mpc::SampleFlow flow(scenario.model.A, scenario.model.B, scenario.sample_time_s);
    std::vector<Eigen::MatrixXd> Phi(kPoints + 1), Gamma(kPoints + 1);
    for (int j = 0; j <= kPoints; ++j) {
      flow.Transition(scenario.sample_time_s * j / kPoints, &Phi[j], &Gamma[j]);
    }
    data.flown.push_back(outcome.executed.front());
    for (std::size_t k = 0; k < steps.size() && k + 1 < outcome.loop.states.size(); ++k) {
      const Eigen::VectorXd& x = outcome.loop.states[k];
      const Eigen::VectorXd& u = steps[k].input;
      if (u.size() != scenario.model.num_inputs()) break;
      for (int j = 1; j <= kPoints; ++j) {
        data.flown.push_back(scenario.model.C * (Phi[j] * x + Gamma[j] * u));
      }
    }
  }
  for (const mpc::StepReport& step : outcome.loop.steps) {
    if (!step.predicted_positions.empty()) data.predicted.push_back(step.predicted_positions);
    if (step.input.size() > 0) data.inputs.push_back(step.input);
  }
  data.start = scenario.start.p_W;
  data.goal = scenario.goal.p_W;
  data.sample_time_s = scenario.sample_time_s;
  data.input_names = scenario.model.input_names;
  data.input_lower = scenario.input.lower;
  data.input_upper = scenario.input.upper;
  return data;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Max(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

namespace {

namespace fs = std::filesystem;

// Where WriteOutput() puts the bytes for `path`.
struct OutputTarget {
  enum class Kind { kStdout, kInPlace, kReplace } kind;
  fs::path path;  // kInPlace: as given; kReplace: the final target of its symbolic links
};

OutputTarget ResolveOutput(const std::string& path) {
  if (path == "-") return {OutputTarget::Kind::kStdout, path};
  std::error_code error;
  // Through every link, as the kernel sees it (also /dev/stdout -> /proc/self/fd/1 -> a pipe).
  const fs::file_status followed = fs::status(path, error);
  if (fs::exists(followed) && !fs::is_regular_file(followed)) {
    return {OutputTarget::Kind::kInPlace, path};
  }
  // A regular file or nothing yet: follow the links by hand, so that a dangling link's target
  // is created and a link's target (not the link) is replaced.
  fs::path target(path);
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(target, error)); ++hops) {
    const fs::path next = fs::read_symlink(target, error);
    if (error) break;
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  return {OutputTarget::Kind::kReplace, target};
}

}  // namespace

std::optional<std::string> CheckWritable(const std::string& path) {
  if (path.empty()) return std::string("an empty path is not a file name");
  const OutputTarget target = ResolveOutput(path);
  std::error_code error;
  switch (target.kind) {
    case OutputTarget::Kind::kStdout:
      return std::nullopt;
    case OutputTarget::Kind::kInPlace:
      if (fs::is_directory(target.path, error)) return path + ": is a directory";
      if (access(target.path.c_str(), W_OK) != 0) return path + ": is not writable";
      return std::nullopt;
    case OutputTarget::Kind::kReplace:
      break;
  }
  const fs::path& file = target.path;
  const std::string shown = file == fs::path(path) ? path : path + " (-> " + file.string() + ")";
  if (file.filename().empty()) return shown + ": is a directory, not a file name";
  const fs::path directory = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(directory, error)) {
    return shown + ": directory " + directory.string() + " does not exist";
  }
  if (access(directory.c_str(), W_OK) != 0) {
    return shown + ": directory " + directory.string() + " is not writable";
  }
  return std::nullopt;
}

void WriteOutput(const std::string& path, const std::string& content) {
  const OutputTarget target = ResolveOutput(path);
  const auto fail = [&path](const std::string& reason) {
    throw std::runtime_error(path + ": cannot be written (" + reason + ")");
  };
  switch (target.kind) {
    case OutputTarget::Kind::kStdout:
      std::cout << content << std::flush;
      if (!std::cout) fail("standard output is closed");
      return;
    case OutputTarget::Kind::kInPlace: {
      std::ofstream out(target.path, std::ios::binary);
      out << content;
      out.flush();
      if (!out) fail(std::strerror(errno));
      return;
    }
    case OutputTarget::Kind::kReplace:
      break;
  }
  const std::string file = target.path.string();
  const std::string temporary = file + ".tmp" + std::to_string(getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      const std::string reason = std::strerror(errno);
      std::remove(temporary.c_str());
      fail(reason);
    }
  }
  if (std::rename(temporary.c_str(), file.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    fail(reason);
  }
}

namespace {

// The verification object of a comparison's strategy (as the result file's).
json VerificationJson(const scenarios::Scenario& scenario, const query::LoopOutcome& outcome) {
  const geometry::TrajectoryCheck& check = outcome.check;
  const query::FlownPathCheck& flown = outcome.flown;
  return {{"sample_collisions", check.sample_collisions},
          {"segment_collisions", check.segment_collisions},
          {"path_collisions", flown.path_collisions},
          {"path_outside_workspace", flown.path_outside_workspace},
          {"min_clearance", Number(check.min_clearance)},
          {"min_segment_clearance", Number(check.min_segment_clearance)},
          {"min_path_clearance", Number(flown.min_path_clearance)},
          {"limit_violations", flown.limit_violations},
          {"max_chord_deviation", flown.max_chord_deviation},
          {"max_flown", MaxFlownJson(scenario, flown)}};
}

// The steps of a comparison's strategy, with their anytime traces.
json StepsJson(const query::LoopOutcome& outcome) {
  json steps = json::array();
  const query::FlownPathCheck& flown = outcome.flown;
  for (const mpc::StepReport& step : outcome.loop.steps) {
    const std::size_t k = steps.size();
    steps.push_back(
        {{"k", step.k},
         {"objective", Number(step.objective)},
         {"status", std::string(mpc::ToString(step.status))},
         {"nodes", step.info.nodes_explored},
         {"qp_solves", step.info.qp_solves},
         {"solve_time_ms", 1e3 * step.info.solve_time_s},
         {"setup_ms", 1e3 * step.setup_time_s},
         {"step_ms", 1e3 * step.step_time_s},
         {"hint_feasible", step.info.hint_feasible},
         {"hint_skipped", step.info.hint_skipped},
         {"incumbent_from_warm_start", step.incumbent_from_warm_start},
         {"fallback", step.fallback},
         {"path_depth", k < flown.step_depth.size() ? json(flown.step_depth[k]) : json(nullptr)}});
    steps.back().update(AnytimeJson(step.info, /*with_trace=*/true));
  }
  return steps;
}

}  // namespace

json ComparisonJson(const scenarios::Scenario& scenario, const query::Comparison& comparison) {
  json strategies = json::array();
  for (std::size_t i = 0; i < comparison.runs.size(); ++i) {
    const query::StrategyRun& run = comparison.runs[i];
    const mpc::ClosedLoopResult& loop = run.outcome.loop;
    const bool all_optimal =
        !loop.steps.empty() &&
        std::all_of(loop.steps.begin(), loop.steps.end(), [](const mpc::StepReport& step) {
          return step.status == mpc::BnbStatus::kOptimal;
        });
    strategies.push_back(
        {{"name", std::string(mpc::ToString(run.strategy))},
         {"status", std::string(mpc::ToString(loop.status))},
         {"all_optimal", all_optimal},
         {"compared_steps", query::ComparedSteps(comparison.runs, i)},
         {"steps", StepsJson(run.outcome)},
         {"guide_time_ms", query::UsesGuide(run.strategy) ? 1e3 * comparison.guide.time_s : 0.0},
         {"verification", VerificationJson(scenario, run.outcome)},
         {"totals",
          {{"nodes", loop.total_nodes},
           {"qp_solves", loop.total_qp_solves},
           {"solve_time_ms", 1e3 * loop.total_solve_time_s},
           {"setup_ms", 1e3 * loop.total_setup_time_s},
           {"prepare_ms", 1e3 * loop.prepare_time_s},
           {"fallbacks", loop.fallbacks},
           {"steps_at_limit", loop.steps_at_limit},
           {"closed_loop_cost", Number(query::ClosedLoopCost(scenario, loop))}}}});
  }
  json budgets = json::array();
  for (const query::BudgetRun& run : comparison.budget_runs) {
    const query::LoopOutcome& outcome = run.outcome;
    const mpc::ClosedLoopResult& loop = outcome.loop;
    budgets.push_back(
        {{"qp_limit", run.qp_limit},
         {"strategy", std::string(mpc::ToString(run.strategy))},
         {"status", std::string(mpc::ToString(loop.status))},
         {"steps", loop.steps.size()},
         {"collisions", outcome.check.sample_collisions + outcome.check.segment_collisions +
                            outcome.flown.path_collisions},
         {"limit_violations", outcome.flown.limit_violations},
         {"outside_workspace",
          outcome.check.outside_workspace_samples + outcome.flown.path_outside_workspace},
         {"steps_at_limit", loop.steps_at_limit},
         {"fallbacks", loop.fallbacks},
         {"qp_solves", loop.total_qp_solves},
         {"closed_loop_cost", Number(run.closed_loop_cost)},
         {"cost_vs_unlimited", Number(run.cost_vs_unlimited)}});
  }
  json out = {{"scenario", scenario.name},
              {"objectives_agree", comparison.disagreement.empty()},
              {"strategies", std::move(strategies)},
              {"budgets", std::move(budgets)}};
  Stamp(&out);
  return out;
}

}  // namespace hmpc::tools
