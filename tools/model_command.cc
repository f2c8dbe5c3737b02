#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "mpc/model.h"
#include "tools/commands.h"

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

struct ModelOptions {
  std::string model = "r50";
  double ts = 1.0;
  bool json = false;
};

}  // namespace

void RegisterModelCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand("model", "Print a model discretized by zero-order hold");
  auto options = std::make_shared<ModelOptions>();
  cmd->add_option("--model", options->model, "Built-in id (r50) or a model JSON file")
      ->capture_default_str();
  cmd->add_option("--ts", options->ts, "Sample time [s], > 0")->capture_default_str();
  cmd->add_flag("--json", options->json, "Print JSON (the only format so far)");
  cmd->callback([run, options] {
    *run = [options] {
      mpc::DiscreteModel model;
      try {
        model = mpc::Discretize(mpc::LoadModel(options->model), options->ts);
      } catch (const mpc::ModelError& e) {
        std::cerr << "hmpc model: " << e.what() << "\n";
        return kExitBadInput;
      }
      const nlohmann::json out = {{"state_names", model.state_names},
                                  {"input_names", model.input_names},
                                  {"Ts", model.Ts},
                                  {"Ad", ToJson(model.Ad)},
                                  {"Bd", ToJson(model.Bd)},
                                  {"C", ToJson(model.C)}};
      std::cout << out.dump(options->json ? 1 : 2) << "\n";
      return kExitOk;
    };
  });
}

}  // namespace hmpc::tools
