#include "hmpc/mpc/model.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace internal {
extern const char kR50ModelJson[];  // generated from mpc/models/r50.json
}  // namespace internal

namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& source, const std::string& key, const std::string& rule) {
  throw ModelError(source + ": " + key + ": " + rule);
}

// Reads an array of equally long arrays of finite numbers.
Eigen::MatrixXd ReadMatrix(const json& root, const std::string& key, const std::string& source) {
  const json& rows = root.at(key);
  if (!rows.is_array() || rows.empty()) Fail(source, key, "must be a non-empty array of rows");
  const std::size_t num_cols = rows[0].is_array() ? rows[0].size() : 0;
  if (num_cols == 0) Fail(source, key + "[0]", "must be a non-empty array of numbers");
  Eigen::MatrixXd m(rows.size(), num_cols);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    if (!rows[i].is_array() || rows[i].size() != num_cols) {
      Fail(source, row_key,
           "must be an array of " + std::to_string(num_cols) + " numbers, as row 0");
    }
    for (std::size_t j = 0; j < num_cols; ++j) {
      const json& v = rows[i][j];
      if (!v.is_number()) Fail(source, row_key + "[" + std::to_string(j) + "]", "must be a number");
      const double value = v.get<double>();
      if (!std::isfinite(value)) {
        Fail(source, row_key + "[" + std::to_string(j) + "]", "must be finite");
      }
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = value;
    }
  }
  return m;
}

std::vector<std::string> ReadNames(const json& root, const std::string& key, int count,
                                   const std::string& default_prefix, const std::string& source) {
  std::vector<std::string> names;
  if (!root.contains(key)) {
    for (int i = 0; i < count; ++i) names.push_back(default_prefix + std::to_string(i));
    return names;
  }
  const json& list = root.at(key);
  if (!list.is_array() || static_cast<int>(list.size()) != count) {
    Fail(source, key, "must be an array of " + std::to_string(count) + " strings");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_string() || list[i].get<std::string>().empty()) {
      Fail(source, key + "[" + std::to_string(i) + "]", "must be a non-empty string");
    }
    names.push_back(list[i].get<std::string>());
  }
  return names;
}

// Optional unit strings, one per state or input; "" where absent.
std::vector<std::string> ReadUnits(const json& root, const std::string& key, int count,
                                   const std::string& source) {
  if (!root.contains(key)) return std::vector<std::string>(static_cast<std::size_t>(count));
  const json& list = root.at(key);
  if (!list.is_array() || static_cast<int>(list.size()) != count) {
    Fail(source, key, "must be an array of " + std::to_string(count) + " strings");
  }
  std::vector<std::string> units;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_string()) Fail(source, key + "[" + std::to_string(i) + "]", "must be a string");
    units.push_back(list[i].get<std::string>());
  }
  return units;
}

// "limits": {"velocity": [5, 5, 3], ...}, checked against the state names.
LimitValues ReadLimits(const json& root, const std::vector<std::string>& state_names,
                       const std::string& source) {
  LimitValues values;
  if (!root.contains("limits")) return values;
  const json& limits = root.at("limits");
  if (!limits.is_object()) Fail(source, "limits", "must be an object of limit groups");
  for (const auto& [key, list] : limits.items()) {
    const std::string where = "limits." + key;
    if (!list.is_array()) Fail(source, where, "must be an array of numbers");
    std::vector<double> numbers;
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].is_number())
        Fail(source, where + "[" + std::to_string(i) + "]", "must be a number");
      numbers.push_back(list[i].get<double>());
    }
    values.emplace_back(key, std::move(numbers));
  }
  try {
    static_cast<void>(MakeStateLimits(state_names, values));
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::size_t at = what.find("failed: ");
    throw ModelError(source + ": " + (at == std::string::npos ? what : what.substr(at + 8)));
  }
  return values;
}

std::string Shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

}  // namespace

LinearModel ParseModelJson(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // syntax errors, and numbers out of range
    throw ModelError(source + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) Fail(source, "(top level)", "must be a JSON object");
  const bool has_continuous = root.contains("Ac") || root.contains("Bc");
  const bool has_discrete = root.contains("Ad") || root.contains("Bd");
  if (has_continuous == has_discrete) {
    Fail(source, "Ac/Bc, Ad/Bd", "exactly one pair must be given (Ac and Bc, or Ad, Bd and Ts)");
  }
  LinearModel model;
  model.is_continuous = has_continuous;
  const std::string a_key = has_continuous ? "Ac" : "Ad";
  const std::string b_key = has_continuous ? "Bc" : "Bd";
  for (const std::string& key : {a_key, b_key}) {
    if (!root.contains(key)) Fail(source, key, "is missing (its pair is given)");
  }
  model.A = ReadMatrix(root, a_key, source);
  model.B = ReadMatrix(root, b_key, source);
  const Eigen::Index nx = model.A.rows();
  if (model.A.cols() != nx) Fail(source, a_key, "must be square (is " + Shape(model.A) + ")");
  if (nx < 3) Fail(source, a_key, "must have at least 3 states (x, y, z come first)");
  if (model.B.rows() != nx) {
    Fail(source, b_key,
         "has " + std::to_string(model.B.rows()) + " rows; expected " + std::to_string(nx) +
             " (rows of " + a_key + ")");
  }
  if (root.contains("C")) {
    model.C = ReadMatrix(root, "C", source);
    if (model.C.rows() != 3 || model.C.cols() != nx) {
      Fail(source, "C", "is " + Shape(model.C) + "; expected 3x" + std::to_string(nx));
    }
  } else {
    model.C = Eigen::MatrixXd::Identity(3, nx);
  }
  if (!has_continuous) {
    if (!root.contains("Ts")) Fail(source, "Ts", "is required with Ad/Bd (the sample time, s)");
    if (!root.at("Ts").is_number()) Fail(source, "Ts", "must be a number");
    model.Ts = root.at("Ts").get<double>();
    if (!(std::isfinite(model.Ts) && model.Ts > 0.0)) Fail(source, "Ts", "must be finite and > 0");
  }
  model.state_names = ReadNames(root, "state_names", static_cast<int>(nx), "x", source);
  model.input_names = ReadNames(root, "input_names", static_cast<int>(model.B.cols()), "u", source);
  model.state_units = ReadUnits(root, "state_units", static_cast<int>(nx), source);
  model.input_units = ReadUnits(root, "input_units", static_cast<int>(model.B.cols()), source);
  model.default_limits = ReadLimits(root, model.state_names, source);
  return model;
}

LinearModel LoadModelFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseModelJson(text.str(), path);
}

std::vector<std::string> BuiltinModelIds() {
  return {"r50"};
}

LinearModel BuiltinModel(const std::string& id) {
  if (id == "r50") return ParseModelJson(internal::kR50ModelJson, "r50");
  throw ModelError("unknown built-in model \"" + id + "\"; built-in models: r50");
}

LinearModel LoadModel(const std::string& id_or_path) {
  for (const std::string& id : BuiltinModelIds()) {
    if (id == id_or_path) return BuiltinModel(id);
  }
  return LoadModelFile(id_or_path);
}

std::pair<Eigen::MatrixXd, Eigen::MatrixXd> DiscretizeZoh(const Eigen::MatrixXd& Ac,
                                                          const Eigen::MatrixXd& Bc, double Ts) {
  HMPC_THROW_UNLESS(Ac.rows() == Ac.cols(), "Ac is " + Shape(Ac) + "; must be square");
  HMPC_THROW_UNLESS(Bc.rows() == Ac.rows(),
                    "Bc is " + Shape(Bc) + "; expected " + std::to_string(Ac.rows()) + " rows");
  HMPC_THROW_UNLESS(Ac.allFinite() && Bc.allFinite(), "Ac and Bc must be finite");
  HMPC_THROW_UNLESS(std::isfinite(Ts) && Ts > 0.0, "Ts = " + std::to_string(Ts) + "; must be > 0");
  const Eigen::Index nx = Ac.rows();
  const Eigen::Index nu = Bc.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nx + nu, nx + nu);
  M.topLeftCorner(nx, nx) = Ac * Ts;
  M.topRightCorner(nx, nu) = Bc * Ts;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(nx, nx), E.topRightCorner(nx, nu)};
}

DiscreteModel Discretize(const LinearModel& model, double Ts) {
  if (!(std::isfinite(Ts) && Ts > 0.0)) {
    throw ModelError("sample time " + std::to_string(Ts) + " s: must be finite and > 0");
  }
  DiscreteModel out;
  out.state_names = model.state_names;
  out.input_names = model.input_names;
  out.C = model.C;
  out.Ts = Ts;
  if (model.is_continuous) {
    std::tie(out.Ad, out.Bd) = DiscretizeZoh(model.A, model.B, Ts);
  } else {
    if (!(std::abs(Ts - model.Ts) <= 1e-12 * model.Ts)) {
      std::ostringstream message;
      message << "the model is discrete at Ts = " << model.Ts
              << " s and cannot be used at sample time " << Ts << " s";
      throw ModelError(message.str());
    }
    out.Ad = model.A;
    out.Bd = model.B;
  }
  return out;
}

}  // namespace hmpc::mpc
