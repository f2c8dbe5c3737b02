#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hmpc/mpc/model.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"

namespace hmpc::tools {
namespace {

nlohmann::json ToJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

// What one model unit of each input does at hover: the rate of every state it
// drives, ẋ_i = Bc(i, j) per unit of input j (continuous models only), largest first.
nlohmann::json InputEffects(const mpc::LinearModel& model) {
  nlohmann::json effects = nlohmann::json::object();
  if (!model.is_continuous) return effects;
  for (int j = 0; j < model.num_inputs(); ++j) {
    std::vector<int> driven;
    for (int i = 0; i < model.num_states(); ++i) {
      if (model.B(i, j) != 0.0) driven.push_back(i);
    }
    std::sort(driven.begin(), driven.end(), [&](int a, int b) {
      return std::abs(model.B(a, j)) > std::abs(model.B(b, j));
    });
    nlohmann::json list = nlohmann::json::array();
    for (const int i : driven) {
      const std::string& unit = model.state_units[static_cast<std::size_t>(i)];
      list.push_back({{"state", model.state_names[static_cast<std::size_t>(i)]},
                      {"rate_per_unit", model.B(i, j)},
                      {"unit", unit.empty() ? "per s" : unit + "/s"}});
    }
    effects[model.input_names[static_cast<std::size_t>(j)]] = std::move(list);
  }
  return effects;
}

struct ModelOptions {
  std::string model = "r50";
  double ts = 1.0;
  bool json = false;
};

}  // namespace

void RegisterModelCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand(
      "model",
      "Print a model discretized by zero-order hold, with its units, what one unit of each input "
      "drives (the R-50's inputs are in the seed's model units: one unit of delta_coll is some "
      "123 m/s^2 of heave, 12.5 g) and its default state limits");
  auto options = std::make_shared<ModelOptions>();
  cmd->add_option("--model", options->model, "Built-in id (r50) or a model JSON file")
      ->capture_default_str();
  cmd->add_option("--ts", options->ts, "Sample time [s], > 0")->capture_default_str();
  cmd->add_flag("--json", options->json, "Print JSON (the only format so far)");
  cmd->callback([run, options] {
    *run = [options] {
      mpc::LinearModel source;
      mpc::DiscreteModel model;
      try {
        source = mpc::LoadModel(options->model);
        model = mpc::Discretize(source, options->ts);
      } catch (const mpc::ModelError& e) {
        std::cerr << "hmpc model: " << e.what() << "\n";
        return kExitBadInput;
      }
      nlohmann::json limits = nlohmann::json::object();
      for (const auto& [group, values] : source.default_limits) limits[group] = values;
      nlohmann::json out = {{"state_names", model.state_names},
                            {"input_names", model.input_names},
                            {"state_units", source.state_units},
                            {"input_units", source.input_units},
                            {"input_effects", InputEffects(source)},
                            {"limits", limits},
                            {"Ts", model.Ts},
                            {"Ad", ToJson(model.Ad)},
                            {"Bd", ToJson(model.Bd)},
                            {"C", ToJson(model.C)}};
      Stamp(&out);
      std::cout << out.dump(options->json ? 1 : 2) << "\n";
      return kExitOk;
    };
  });
}

}  // namespace hmpc::tools
