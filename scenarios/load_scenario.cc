#include "hmpc/scenarios/load_scenario.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"
#include "hmpc/scenarios/internal/loader_rules.h"

namespace hmpc::scenarios {
namespace {

using internal::CheckCrossRules;
using internal::Compose;
using internal::DescribeBox;
using internal::EndpointKey;
using internal::FormatNumber;
using internal::Got;
using internal::HoverState;
using internal::IsName;
using internal::IsPlainScalar;
using internal::JoinNames;
using internal::kPi;
using internal::LimitRule;
using internal::ModelLimits;
using internal::Problem;
using internal::Quote;
using internal::RawValue;
using internal::ReadNumber;
using internal::ReadPositive;
using internal::ResolveLimits;
using internal::ResolveSegmentSafe;
using internal::Rule;
using internal::Setting;
using internal::Settings;
using internal::ToRaw;

// ---------------------------------------------------------------------------
// The loader.

// A node with the key path and the 1-based line where it was written.
struct Located {
  YAML::Node node;
  std::string path;
  int line = 0;
};

struct Entry {
  std::string key;
  Located value;
};

int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : fallback;
}

class Loader {
 public:
  Loader(std::string source, std::string base_dir, const LoadOptions& options)
      : source_(std::move(source)), base_dir_(std::move(base_dir)), options_(options) {}

  Scenario Load(const std::string& text);

 private:
  [[noreturn]] void Fail(int line, const std::string& path, const std::string& rule) const {
    throw ScenarioError(source_, line, path, rule);
  }
  void Check(const Located& where, const Rule& broken) const {
    if (broken) Fail(where.line, where.path, *broken);
  }

  std::vector<Entry> ReadMap(const Located& where, const std::vector<std::string>& allowed);
  static const Located* Find(const std::vector<Entry>& entries, const std::string& key);
  const Located& Require(const std::vector<Entry>& entries, const Located& where,
                         const std::string& key) const;
  Located Element(const Located& list, std::size_t i, const YAML::Node& node) const;

  std::string ReadString(const Located& where) const;
  double ReadNumberAt(const Located& where) const;
  Eigen::VectorXd ReadVector(const Located& where, Eigen::Index size,
                             const std::string& what) const;
  void ReadModel(const Located& where);
  void ReadEndpoint(const Located& where, bool is_goal, Endpoint* endpoint);
  void ReadInput(const Located& where);
  void ReadWorkspace(const Located& where);
  void ReadObstacles(const Located& where);
  void ReadLimits(const Located& where);
  void ReadSection(const Located& where);
  void CheckPlacement() const;

  std::string source_;
  std::string base_dir_;
  const LoadOptions& options_;
  Scenario scenario_;
  std::optional<std::array<int, 3>> position_states_;
  std::map<std::string, int> obstacle_lines_;  // obstacles[i] -> line
};

std::vector<Entry> Loader::ReadMap(const Located& where, const std::vector<std::string>& allowed) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kMap) {
    Fail(where.line, where.path, "must be a map (got " + Got(raw, true) + ")");
  }
  std::vector<Entry> entries;
  std::map<std::string, int> first_line;
  for (auto it = where.node.begin(); it != where.node.end(); ++it) {
    // Copies: the iterator's operator-> returns a temporary proxy.
    const YAML::Node key_node = it->first;
    const YAML::Node value_node = it->second;
    const int key_line = LineOf(key_node, where.line);
    const RawValue key = ToRaw(key_node);
    if (key.kind != RawValue::Kind::kScalar) {
      Fail(key_line, where.path, "keys must be names (got " + Got(key, true) + " as a key)");
    }
    const std::string path = where.path.empty() ? key.text : where.path + "." + key.text;
    if (std::find(allowed.begin(), allowed.end(), key.text) == allowed.end()) {
      Fail(key_line, path, "unknown key; expected one of " + JoinNames(allowed));
    }
    const auto [previous, inserted] = first_line.emplace(key.text, key_line);
    if (!inserted) {
      Fail(key_line, path,
           "duplicate key (first given at line " + std::to_string(previous->second) + ")");
    }
    // A missing value (null) has the mark of whatever follows it: use the key's line.
    const int line = value_node.IsNull() ? key_line : LineOf(value_node, key_line);
    entries.push_back(Entry{key.text, Located{value_node, path, line}});
    scenario_.lines[path] = line;
  }
  return entries;
}

const Located* Loader::Find(const std::vector<Entry>& entries, const std::string& key) {
  for (const Entry& entry : entries) {
    if (entry.key == key) return &entry.value;
  }
  return nullptr;
}

const Located& Loader::Require(const std::vector<Entry>& entries, const Located& where,
                               const std::string& key) const {
  const Located* found = Find(entries, key);
  if (found == nullptr) {
    Fail(where.line, where.path.empty() ? key : where.path + "." + key, "missing required key");
  }
  return *found;
}

Located Loader::Element(const Located& list, std::size_t i, const YAML::Node& node) const {
  return Located{node, list.path + "[" + std::to_string(i) + "]",
                 node.IsNull() ? list.line : LineOf(node, list.line)};
}

std::string Loader::ReadString(const Located& where) const {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kScalar) {
    Fail(where.line, where.path, "must be a string (got " + Got(raw, true) + ")");
  }
  return raw.text;
}

double Loader::ReadNumberAt(const Located& where) const {
  double value = 0.0;
  Check(where, ReadNumber(ToRaw(where.node), &value));
  return value;
}

Eigen::VectorXd Loader::ReadVector(const Located& where, Eigen::Index size,
                                   const std::string& what) const {
  const RawValue raw = ToRaw(where.node);
  const std::string expected = std::to_string(size) + " numbers" + what;
  if (raw.kind != RawValue::Kind::kList) {
    Fail(where.line, where.path, "must be a list of " + expected + " (got " + Got(raw, true) + ")");
  }
  if (where.node.size() != static_cast<std::size_t>(size)) {
    Fail(where.line, where.path,
         "must have " + expected + " (got " + std::to_string(where.node.size()) + ")");
  }
  Eigen::VectorXd v(size);
  std::size_t i = 0;
  for (auto it = where.node.begin(); it != where.node.end(); ++it, ++i) {
    v[static_cast<Eigen::Index>(i)] = ReadNumberAt(Element(where, i, *it));
  }
  return v;
}

void Loader::ReadModel(const Located& where) {
  scenario_.model_id = ReadString(where);
  if (scenario_.model_id.empty()) {
    Fail(where.line, where.path,
         "must be a built-in model id (" + JoinNames(mpc::BuiltinModelIds()) +
             ") or the path of a model JSON file (got \"\")");
  }
  const std::vector<std::string> builtin = mpc::BuiltinModelIds();
  if (std::find(builtin.begin(), builtin.end(), scenario_.model_id) != builtin.end()) {
    scenario_.model_path = scenario_.model_id;
  } else {
    std::filesystem::path path(scenario_.model_id);
    if (path.is_relative() && !base_dir_.empty()) path = std::filesystem::path(base_dir_) / path;
    scenario_.model_path = path.lexically_normal().string();
  }
  try {
    scenario_.model = options_.load_model ? options_.load_model(scenario_.model_path)
                                          : mpc::LoadModel(scenario_.model_path);
  } catch (const mpc::ModelError& e) {
    Fail(where.line, where.path, e.what());
  } catch (const std::exception& e) {
    Fail(where.line, where.path, std::string("cannot load the model: ") + e.what());
  }
  position_states_ = mpc::FindPositionStates(scenario_.model.C);
}

void Loader::ReadEndpoint(const Located& where, bool is_goal, Endpoint* endpoint) {
  const std::vector<Entry> entries =
      ReadMap(where, is_goal ? std::vector<std::string>{"position", "state", "tolerance"}
                             : std::vector<std::string>{"position", "state"});
  const Located* position = Find(entries, "position");
  const Located* state = Find(entries, "state");
  if ((position == nullptr) == (state == nullptr)) {
    const int line = position == nullptr ? where.line : std::max(position->line, state->line);
    Fail(line, where.path,
         std::string("must have exactly one of position, state (got ") +
             (position == nullptr ? "neither" : "both") + ")");
  }
  const int nx = scenario_.model.num_states();
  if (position != nullptr) {
    endpoint->form = PointForm::kPosition;
    endpoint->p_W = ReadVector(*position, 3, " [x, y, z]");
    if (!position_states_) {
      Fail(position->line, position->path,
           "the model's C does not select three position states, so the hover state is "
           "undefined; give " +
               where.path + ".state instead");
    }
    endpoint->state = HoverState(endpoint->p_W, *position_states_, nx);
  } else {
    endpoint->form = PointForm::kState;
    endpoint->state = ReadVector(*state, nx, ", one per model state");
    endpoint->p_W = scenario_.model.C * endpoint->state;
  }
  if (const Located* tolerance = Find(entries, "tolerance")) {
    Check(*tolerance, ReadPositive(ToRaw(tolerance->node), &scenario_.goal_tolerance_m));
  }
}

void Loader::ReadInput(const Located& where) {
  const std::vector<Entry> entries = ReadMap(where, {"lower", "upper", "lower_deg", "upper_deg"});
  std::vector<std::string> given;
  for (const Entry& entry : entries) given.push_back(entry.key);
  std::vector<std::string> sorted = given;
  std::sort(sorted.begin(), sorted.end());
  const bool model_units = sorted == std::vector<std::string>{"lower", "upper"};
  const bool degrees = sorted == std::vector<std::string>{"lower_deg", "upper_deg"};
  if (!model_units && !degrees) {
    Fail(where.line, where.path,
         "must have exactly one pair, lower/upper or lower_deg/upper_deg (got " +
             (given.empty() ? std::string("none") : JoinNames(given)) + ")");
  }
  const std::string suffix = degrees ? "_deg" : "";
  const Located& lower_at = *Find(entries, "lower" + suffix);
  const Located& upper_at = *Find(entries, "upper" + suffix);
  const int nu = scenario_.model.num_inputs();
  const Eigen::VectorXd lower = ReadVector(lower_at, nu, ", one per model input");
  const Eigen::VectorXd upper = ReadVector(upper_at, nu, ", one per model input");
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!(lower[i] <= upper[i])) {
      const std::string index = "[" + std::to_string(i) + "]";
      Fail(LineOf(lower_at.node[static_cast<std::size_t>(i)], lower_at.line), lower_at.path + index,
           "must be <= upper" + suffix + index + " (" + FormatNumber(lower[i]) + " > " +
               FormatNumber(upper[i]) + ")");
    }
  }
  // ±30° written as ±0.5236: degrees that look like radians.
  if (degrees && std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff()) < 2.0 &&
      (lower.cwiseAbs().maxCoeff() > 0.0 || upper.cwiseAbs().maxCoeff() > 0.0)) {
    scenario_.warnings.push_back(Compose(
        source_, lower_at.line, lower_at.path,
        "every value of lower_deg and upper_deg is below 2 in magnitude: they look like "
        "radians, but are read as degrees (a bound of " +
            FormatNumber(std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff())) +
            " deg = " +
            FormatNumber(std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff()) * kPi /
                         180.0) +
            " model units); write lower/upper for model units"));
  }
  scenario_.input.given_in = degrees ? InputUnits::kDegrees : InputUnits::kModel;
  // pi/180 first: x * pi would overflow for |x| near the largest double.
  const double scale = degrees ? kPi / 180.0 : 1.0;
  scenario_.input.lower = lower * scale;
  scenario_.input.upper = upper * scale;
}

void Loader::ReadWorkspace(const Located& where) {
  const std::vector<Entry> entries = ReadMap(where, {"min", "max"});
  const Located& min_at = Require(entries, where, "min");
  const Located& max_at = Require(entries, where, "max");
  scenario_.workspace.min_W = ReadVector(min_at, 3, " [x, y, z]");
  scenario_.workspace.max_W = ReadVector(max_at, 3, " [x, y, z]");
  for (std::size_t i = 0; i < 3; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (!(scenario_.workspace.max_W[k] > scenario_.workspace.min_W[k])) {
      const std::string index = "[" + std::to_string(i) + "]";
      Fail(LineOf(max_at.node[i], max_at.line), max_at.path + index,
           "must be greater than min" + index + " (" + FormatNumber(scenario_.workspace.max_W[k]) +
               " <= " + FormatNumber(scenario_.workspace.min_W[k]) + ")");
    }
  }
}

void Loader::ReadObstacles(const Located& where) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kList) {
    Fail(where.line, where.path,
         "must be a list of boxes {name, min, max} (got " + Got(raw, true) + ")");
  }
  std::map<std::string, std::size_t> names;
  std::size_t i = 0;
  for (auto it = where.node.begin(); it != where.node.end(); ++it, ++i) {
    const Located at = Element(where, i, *it);
    scenario_.lines[at.path] = at.line;
    const std::vector<Entry> entries = ReadMap(at, {"name", "min", "max"});
    Obstacle obstacle;
    obstacle.name = "obstacle" + std::to_string(i);
    const Located* name_at = Find(entries, "name");
    if (name_at != nullptr) {
      obstacle.name = ReadString(*name_at);
      if (!IsName(obstacle.name)) {
        Fail(name_at->line, name_at->path,
             "must match [A-Za-z0-9_-]+ (got " + Quote(obstacle.name) + ")");
      }
    }
    const Located& min_at = Require(entries, at, "min");
    const Located& max_at = Require(entries, at, "max");
    obstacle.box.min_W = ReadVector(min_at, 3, " [x, y, z]");
    obstacle.box.max_W = ReadVector(max_at, 3, " [x, y, z]");
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto k = static_cast<Eigen::Index>(axis);
      if (!(obstacle.box.max_W[k] > obstacle.box.min_W[k])) {
        const std::string index = "[" + std::to_string(axis) + "]";
        Fail(LineOf(max_at.node[axis], max_at.line), max_at.path + index,
             "must be greater than min" + index + " (" + FormatNumber(obstacle.box.max_W[k]) +
                 " <= " + FormatNumber(obstacle.box.min_W[k]) + ")");
      }
    }
    const auto [previous, inserted] = names.emplace(obstacle.name, i);
    if (!inserted) {
      Fail(name_at != nullptr ? name_at->line : at.line,
           name_at != nullptr ? name_at->path : at.path,
           "name " + Quote(obstacle.name) + " is already used by obstacles[" +
               std::to_string(previous->second) + "]; names must be unique");
    }
    scenario_.obstacles.push_back(std::move(obstacle));
  }
}

// `limits: none`, or a map of groups, each a list of positive numbers in the
// group's unit or `none`; groups not named keep the model's defaults.
void Loader::ReadLimits(const Located& where) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind == RawValue::Kind::kScalar && IsPlainScalar(raw) && raw.text == "none") {
    for (LimitsConfig::Group& group : scenario_.limits.groups) {
      group.values.clear();
      group.source = LimitSource::kOff;
    }
    scenario_.limits.state = mpc::MakeStateLimits(scenario_.model.state_names, {});
    return;
  }
  if (raw.kind != RawValue::Kind::kMap) {
    Fail(where.line, where.path,
         "must be none or a map of velocity, attitude_deg, rate_deg_s, flapping_deg (got " +
             Got(raw, false) + ")");
  }
  std::vector<std::string> keys;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) keys.emplace_back(group.key);
  for (const Entry& entry : ReadMap(where, keys)) {
    const mpc::LimitGroup& group = *mpc::FindLimitGroup(entry.key);
    LimitsConfig::Group& out =
        *std::find_if(scenario_.limits.groups.begin(), scenario_.limits.groups.end(),
                      [&](const LimitsConfig::Group& g) {
                        return g.key == entry.key;
                      });
    const RawValue value = ToRaw(entry.value.node);
    if (value.kind == RawValue::Kind::kScalar && IsPlainScalar(value) && value.text == "none") {
      out.values.clear();
      out.source = LimitSource::kOff;
      continue;
    }
    std::string names;
    for (const char* state : group.states) names += std::string(names.empty() ? "" : ", ") + state;
    const Eigen::VectorXd values =
        ReadVector(entry.value, static_cast<Eigen::Index>(group.states.size()),
                   " [" + names + "] in " + group.unit + ", or none");
    for (Eigen::Index k = 0; k < values.size(); ++k) {
      if (!(values[k] > 0.0)) {
        Fail(LineOf(entry.value.node[static_cast<std::size_t>(k)], entry.value.line),
             entry.value.path + "[" + std::to_string(k) + "]",
             "must be > 0 (a bound on |" + std::string(group.states[static_cast<std::size_t>(k)]) +
                 "| in " + group.unit + "; got " + FormatNumber(values[k]) + ")");
      }
    }
    out.values.assign(values.data(), values.data() + values.size());
    out.source = LimitSource::kFile;
    try {
      ResolveLimits(scenario_.model, &scenario_.limits);
    } catch (const std::invalid_argument& e) {
      Fail(entry.value.line, entry.value.path, LimitRule(e));
    }
  }
  ResolveLimits(scenario_.model, &scenario_.limits);
}

// Reads an mpc, planner or solver map (or mpc.weights) by the Settings() table.
void Loader::ReadSection(const Located& where) {
  const std::string prefix = where.path + ".";
  std::vector<std::string> allowed;
  for (const Setting& setting : Settings()) {
    const std::string_view key = setting.key;
    if (key.substr(0, prefix.size()) != prefix) continue;
    const std::string child(
        key.substr(prefix.size(), key.find('.', prefix.size()) - prefix.size()));
    if (std::find(allowed.begin(), allowed.end(), child) == allowed.end()) {
      allowed.push_back(child);
    }
  }
  for (const Entry& entry : ReadMap(where, allowed)) {
    const auto setting = std::find_if(Settings().begin(), Settings().end(), [&](const Setting& s) {
      return entry.value.path == s.key;
    });
    if (setting == Settings().end()) {
      ReadSection(entry.value);  // a nested map: mpc.weights
    } else {
      Check(entry.value, setting->apply(ToRaw(entry.value.node), &scenario_));
    }
  }
}

// Start, goal and obstacles against the workspace.
void Loader::CheckPlacement() const {
  static constexpr const char* kAxes[] = {"x", "y", "z"};
  const geometry::Box& workspace = scenario_.workspace;
  const std::pair<const char*, const Endpoint*> endpoints[] = {{"start", &scenario_.start},
                                                               {"goal", &scenario_.goal}};
  for (const auto& [which, endpoint] : endpoints) {
    const std::string key = EndpointKey(which, *endpoint);
    const int line = scenario_.lines.at(key);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto k = static_cast<Eigen::Index>(axis);
      const double p = endpoint->p_W[k];
      if (p >= workspace.min_W[k] && p <= workspace.max_W[k]) continue;
      std::string path = key;
      if (endpoint->form == PointForm::kPosition) {
        path += "[" + std::to_string(axis) + "]";
      } else if (position_states_) {
        path += "[" + std::to_string((*position_states_)[axis]) + "]";
      }
      Fail(line, path,
           std::string("must be inside the workspace: ") + kAxes[axis] + " in [" +
               FormatNumber(workspace.min_W[k]) + ", " + FormatNumber(workspace.max_W[k]) +
               "] (got " + FormatNumber(p) + ")");
    }
  }
  for (std::size_t j = 0; j < scenario_.obstacles.size(); ++j) {
    const geometry::Box& box = scenario_.obstacles[j].box;
    const bool overlaps = (box.max_W.array() > workspace.min_W.array()).all() &&
                          (box.min_W.array() < workspace.max_W.array()).all();
    if (!overlaps) {
      const std::string path = "obstacles[" + std::to_string(j) + "]";
      Fail(scenario_.lines.at(path), path,
           "lies outside the workspace (" + DescribeBox(box) + "; workspace " +
               DescribeBox(workspace) + ")");
    }
  }
}

// Counts documents: yaml-cpp 0.7's YAML::LoadAll() never returns on some invalid
// text. For a ',' outside a flow collection the parser emits an empty document
// without consuming the token, forever (and the list of documents grows without
// bound). So documents are counted with a cap and a progress check, and only the
// first is built, by YAML::Load().
class DocumentStarts final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::vector<YAML::Mark> starts;
};

Scenario Loader::Load(const std::string& text) {
  YAML::Node document;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts documents;
    constexpr std::size_t kEnough = 3;  // two tell "more than one"; a third finds a stuck parser
    while (documents.starts.size() < kEnough && parser.HandleNextDocument(documents)) {
      const std::size_t n = documents.starts.size();
      if (n >= 2 && documents.starts[n - 1].pos == documents.starts[n - 2].pos) {
        const YAML::Mark& at = documents.starts[n - 1];
        const std::size_t pos = static_cast<std::size_t>(std::max(at.pos, 0));
        Fail(at.line + 1, "",
             "YAML syntax error: unexpected " + Quote(text.substr(std::min(pos, text.size()), 1)) +
                 " (column " + std::to_string(at.column + 1) + ")");
      }
    }
    if (documents.starts.size() > 1) {
      Fail(documents.starts[1].line + 1, "", "holds more than one YAML document; expected one");
    }
    document = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Fail(e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax error: " + e.msg);
  }
  static const std::vector<std::string> kRequired = {"name", "model", "sample_time", "start",
                                                     "goal", "input", "workspace"};
  if (!document.IsDefined() || document.IsNull()) {
    Fail(1, "", "the file is empty; expected a map with the keys " + JoinNames(kRequired));
  }
  const Located root{document, "", LineOf(document, 1)};
  if (!root.node.IsMap()) {
    Fail(root.line, "",
         "must be a map of the scenario's keys (got " + Got(ToRaw(root.node), true) + ")");
  }
  scenario_.file = source_;
  const std::vector<Entry> entries =
      ReadMap(root, {"name", "description", "model", "sample_time", "start", "goal", "input",
                     "workspace", "obstacles", "limits", "mpc", "planner", "solver"});
  for (const std::string& key : kRequired) Require(entries, root, key);

  const Located& name = *Find(entries, "name");
  scenario_.name = ReadString(name);
  if (!IsName(scenario_.name)) {
    Fail(name.line, name.path, "must match [A-Za-z0-9_-]+ (got " + Quote(scenario_.name) + ")");
  }
  if (const Located* description = Find(entries, "description")) {
    scenario_.description = ReadString(*description);
    const std::size_t end = scenario_.description.find_last_not_of(" \t\r\n");
    scenario_.description.erase(end == std::string::npos ? 0 : end + 1);
  }
  ReadModel(*Find(entries, "model"));
  scenario_.limits = ModelLimits(scenario_.model);
  ResolveLimits(scenario_.model, &scenario_.limits);  // checked when the model was parsed

  const Located& sample_time = *Find(entries, "sample_time");
  Check(sample_time, ReadPositive(ToRaw(sample_time.node), &scenario_.sample_time_s));
  if (!scenario_.model.is_continuous) {
    try {
      static_cast<void>(mpc::Discretize(scenario_.model, scenario_.sample_time_s));
    } catch (const mpc::ModelError& e) {
      Fail(sample_time.line, sample_time.path, e.what());
    }
  }

  ReadEndpoint(*Find(entries, "start"), /*is_goal=*/false, &scenario_.start);
  ReadEndpoint(*Find(entries, "goal"), /*is_goal=*/true, &scenario_.goal);
  ReadInput(*Find(entries, "input"));
  ReadWorkspace(*Find(entries, "workspace"));
  if (const Located* obstacles = Find(entries, "obstacles")) ReadObstacles(*obstacles);
  if (const Located* limits = Find(entries, "limits")) ReadLimits(*limits);
  for (const char* section : {"mpc", "planner", "solver"}) {
    if (const Located* at = Find(entries, section)) ReadSection(*at);
  }

  CheckPlacement();
  if (const std::optional<Problem> problem = CheckCrossRules(scenario_)) {
    Fail(scenario_.lines.at(problem->key), problem->key, problem->rule);
  }
  ResolveSegmentSafe(&scenario_.mpc, scenario_.model.is_continuous);
  return std::move(scenario_);
}

}  // namespace

ScenarioError::ScenarioError(std::string source, int line, std::string key, std::string rule)
    : std::runtime_error(Compose(source, line, key, rule)),
      source_(std::move(source)),
      line_(line),
      key_(std::move(key)),
      rule_(std::move(rule)) {}

Scenario LoadScenario(const std::string& path, const LoadOptions& options) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError(path, 0, "", "cannot read the file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(path, 0, "", std::string("cannot read the file: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, "", "cannot read the file: read error");
  return LoadScenarioFromString(text.str(), path,
                                std::filesystem::path(path).parent_path().string(), options);
}

Scenario LoadScenarioFromString(const std::string& text, const std::string& source_name,
                                const std::string& base_dir, const LoadOptions& options) {
  Loader loader(source_name, base_dir, options);
  try {
    return loader.Load(text);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    // Only the parse can throw these; kept as a safety net so that callers see one type.
    throw ScenarioError(source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                        std::string("YAML error: ") + e.msg);
  }
}

}  // namespace hmpc::scenarios
