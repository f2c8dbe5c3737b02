// The compiled part of the Python package `hmpc` (tools/python/hmpc/__init__.py
// is its face): thin calls into hmpc::query that return the same JSON objects
// as the command-line tool, converted to Python dicts and lists. NumPy arrays
// are made on the Python side, from these, when they are first asked for.

#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/qps.h"
#include "hmpc/mpc/model.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/scenarios/scenario.h"
#include "hmpc/tools/outputs.h"
#include "hmpc/tools/query/comparison.h"
#include "hmpc/tools/query/query.h"

#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace hmpc::tools {
namespace {

// The Python exception classes of hmpc/__init__.py, handed over once at import.
// Kept alive for the process (never destroyed: interpreter shutdown order).
py::object* scenario_error_type = nullptr;

// Thrown by the per-step hook when a Python exception (KeyboardInterrupt from
// Ctrl-C, or one raised by the user's on_step) is pending, so that the closed
// loop unwinds; the exception itself stays set in the interpreter.
struct PythonErrorPending {};

template <typename Json>
py::object ToPython(const Json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(value.template get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(value.template get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(value.template get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(value.template get<double>());
    case nlohmann::json::value_t::string:
      return py::str(value.template get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list list(value.size());
      std::size_t i = 0;
      for (const Json& item : value) list[i++] = ToPython(item);
      return std::move(list);
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (auto it = value.begin(); it != value.end(); ++it) {
        dict[py::str(it.key())] = ToPython(it.value());
      }
      return std::move(dict);
    }
    case nlohmann::json::value_t::binary:
    case nlohmann::json::value_t::discarded:
      break;
  }
  return py::none();
}

py::list Rows(const std::vector<Eigen::VectorXd>& rows) {
  py::list out(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out[i] = std::vector<double>(rows[i].data(), rows[i].data() + rows[i].size());
  }
  return out;
}

py::list Rows(const Eigen::MatrixXd& m) {
  py::list out(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> row(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index j = 0; j < m.cols(); ++j) row[static_cast<std::size_t>(j)] = m(i, j);
    out[static_cast<std::size_t>(i)] = std::move(row);
  }
  return out;
}

// Runs `work` without the GIL, asking the interpreter for pending signals
// (Ctrl-C) at every call of the returned hook, and calling `on_step` (a Python
// callable or None) there with a dict of the step. A pending Python exception
// ends the work and is raised to the caller.
template <typename Result>
Result RunInterruptible(
    const py::object& on_step,
    const std::function<Result(const std::function<void(const mpc::StepReport&)>&)>& work) {
  const auto hook = [&on_step](const mpc::StepReport& step) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw PythonErrorPending{};
    if (on_step.is_none()) return;
    try {
      py::dict report;
      report["k"] = step.k;
      report["status"] = std::string(mpc::ToString(step.status));
      report["objective"] = step.objective;
      report["nodes"] = step.info.nodes_explored;
      report["qp_solves"] = step.info.qp_solves;
      report["solve_time_ms"] = 1e3 * step.info.solve_time_s;
      report["state"] =
          std::vector<double>(step.state.data(), step.state.data() + step.state.size());
      on_step(report);
    } catch (py::error_already_set& e) {
      e.restore();
      throw PythonErrorPending{};
    }
  };
  std::optional<Result> result;
  bool pending = false;
  {
    py::gil_scoped_release no_gil;
    try {
      result.emplace(work(hook));
    } catch (const PythonErrorPending&) {
      pending = true;
    }
  }
  if (pending) throw py::error_already_set();
  return std::move(*result);
}

scenarios::Scenario WithOverrides(
    scenarios::Scenario scenario,
    const std::vector<std::pair<std::string, std::string>>& overrides) {
  scenarios::ApplyOverrides(&scenario, overrides);
  return scenario;
}

py::dict Plan(const scenarios::Scenario& scenario, const py::object& on_step) {
  const query::Query planned = RunInterruptible<query::Query>(
      on_step, [&scenario](const std::function<void(const mpc::StepReport&)>& hook) {
        return query::RunQuery(scenario, hook);
      });
  py::dict out;
  out["result"] = ToPython(ResultJson(scenario, planned.guide, planned.outcome, planned.strategy));
  out["states"] = Rows(planned.outcome.loop.states);
  out["safe"] = planned.outcome.IsSafe();
  return out;
}

py::object CompareStrategies(const scenarios::Scenario& scenario,
                             const std::vector<std::string>& names,
                             const std::vector<int>& budgets) {
  std::vector<mpc::WarmStartStrategy> strategies;
  for (const std::string& name : names) {
    const std::optional<mpc::WarmStartStrategy> strategy = query::ParseStrategy(name);
    if (!strategy) {
      throw py::value_error("strategies: unknown strategy \"" + name +
                            "\"; must be none, guide, shift, guide+shift or optimal");
    }
    strategies.push_back(*strategy);
  }
  query::Comparison
      comparison;  // query::Compare() rejects no strategies and budgets < 1 (ValueError)
  {
    py::gil_scoped_release no_gil;
    comparison = query::Compare(scenario, strategies, budgets);
  }
  return ToPython(ComparisonJson(scenario, comparison));
}

py::dict ExportStep(const scenarios::Scenario& scenario, int step, const std::string& path) {
  if (const std::optional<std::string> error = CheckWritable(path)) {  // before any work
    PyErr_SetString(PyExc_OSError, error->c_str());
    throw py::error_already_set();
  }
  mpc::HybridMpcProblem problem;
  {
    py::gil_scoped_release no_gil;
    problem = query::StepProblem(scenario, step);
    mpc::WriteQpsFile(problem.miqp, path, scenario.name + "_step" + std::to_string(step));
  }
  py::dict out;
  out["path"] = path;
  out["step"] = step;
  out["variables"] = problem.miqp.num_variables();
  out["binaries"] = problem.miqp.num_binaries();
  out["rows"] = problem.miqp.num_constraints();
  out["constant"] = problem.miqp.constant;
  return out;
}

py::object SolveFile(const std::string& path, bool fixed, int node_limit, double time_limit_s) {
  if (node_limit < 1) throw py::value_error("node_limit: must be >= 1");
  if (!(time_limit_s >= 0.0)) throw py::value_error("time_limit: must be >= 0 (0 = off)");
  mpc::BnbResult result;
  {
    py::gil_scoped_release no_gil;
    const mpc::Miqp problem =
        mpc::ReadQpsFile(path, fixed ? mpc::MpsFormat::kFixed : mpc::MpsFormat::kFree);
    mpc::BnbSettings settings;
    settings.max_nodes = node_limit;
    settings.time_limit_s = time_limit_s;
    mpc::BranchAndBound solver(problem.num_variables(), problem.num_constraints(),
                               problem.num_binaries(), settings);
    solver.Solve(problem, std::nullopt, &result);
  }
  if (result.status == mpc::BnbStatus::kInvalidInput) throw py::value_error(result.info.message);
  return ToPython(SolveJson(result, 1e3 * result.info.solve_time_s));
}

py::dict Model(const std::string& id_or_path, double ts) {
  const mpc::DiscreteModel model = mpc::Discretize(mpc::LoadModel(id_or_path), ts);
  py::dict out;
  out["Ad"] = Rows(model.Ad);
  out["Bd"] = Rows(model.Bd);
  out["C"] = Rows(model.C);
  out["Ts"] = model.Ts;
  out["state_names"] = model.state_names;
  out["input_names"] = model.input_names;
  return out;
}

void TranslateErrors(std::exception_ptr error) {
  try {
    if (error) std::rethrow_exception(error);
  } catch (const scenarios::ScenarioError& e) {
    if (scenario_error_type == nullptr) throw;
    const py::object instance =
        (*scenario_error_type)(e.what(), e.source(), e.line(), e.key(), e.rule());
    PyErr_SetObject(scenario_error_type->ptr(), instance.ptr());
  } catch (const mpc::ModelError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const mpc::QpsError& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const query::StepNotReached& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
}

}  // namespace
}  // namespace hmpc::tools

PYBIND11_MODULE(_hmpc, m) {
  using namespace hmpc::tools;
  namespace scenarios = hmpc::scenarios;
  m.doc() = "The compiled core of the hmpc package; use the functions of `hmpc` instead.";

  py::class_<scenarios::Scenario>(m, "_Scenario")
      .def_readonly("name", &scenarios::Scenario::name)
      .def_readonly("file", &scenarios::Scenario::file)
      .def_readonly("warnings", &scenarios::Scenario::warnings)
      .def_readonly("overrides", &scenarios::Scenario::overrides)
      .def("config_json", [](const scenarios::Scenario& s) {
        return scenarios::ToJson(s, -1);
      });

  m.def("_register_errors", [](py::object scenario_error) {
    scenario_error_type = new py::object(std::move(scenario_error));  // lives as long as the module
  });
  py::register_exception_translator(&TranslateErrors);

  m.def(
      "load_scenario",
      [](const std::string& path) {
        return scenarios::LoadScenario(path);
      },
      py::arg("path"));
  m.def(
      "load_scenario_text",
      [](const std::string& text, const std::string& source_name, const std::string& base_dir) {
        return scenarios::LoadScenarioFromString(text, source_name, base_dir);
      },
      py::arg("text"), py::arg("source_name"), py::arg("base_dir"));
  m.def("with_overrides", &WithOverrides, py::arg("scenario"), py::arg("overrides"));
  m.def("overridable_options", [] {
    std::vector<std::string> options;
    for (const scenarios::OverridableKey& key : scenarios::OverridableKeys()) {
      options.push_back(key.option);
    }
    return options;
  });
  m.def("plan", &Plan, py::arg("scenario"), py::arg("on_step"));
  m.def("compare", &CompareStrategies, py::arg("scenario"), py::arg("strategies"),
        py::arg("budgets"));
  m.def("export_step", &ExportStep, py::arg("scenario"), py::arg("step"), py::arg("path"));
  m.def("solve_file", &SolveFile, py::arg("path"), py::arg("fixed"), py::arg("node_limit"),
        py::arg("time_limit"));
  m.def("model", &Model, py::arg("model"), py::arg("ts"));
  m.attr("default_node_limit") = hmpc::mpc::BnbSettings{}.max_nodes;
}
