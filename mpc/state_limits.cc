#include "hmpc/mpc/state_limits.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

}  // namespace

const std::vector<LimitGroup>& LimitGroups() {
  static const std::vector<LimitGroup> kGroups = {
      {"velocity", "m/s", 1.0, {"u", "v", "w"}},
      {"attitude_deg", "deg", kDegree, {"theta", "phi"}},
      {"rate_deg_s", "deg/s", kDegree, {"p", "q", "r"}},
      {"flapping_deg", "deg", kDegree, {"a", "b"}},
  };
  return kGroups;
}

const LimitGroup* FindLimitGroup(const std::string& key) {
  for (const LimitGroup& group : LimitGroups()) {
    if (key == group.key) return &group;
  }
  return nullptr;
}

int StateLimits::num_limited() const {
  int count = 0;
  for (Eigen::Index i = 0; i < bound.size(); ++i) count += IsLimited(static_cast<int>(i)) ? 1 : 0;
  return count;
}

StateLimits MakeStateLimits(const std::vector<std::string>& state_names,
                            const LimitValues& values) {
  StateLimits limits;
  limits.bound = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(state_names.size()),
                                           std::numeric_limits<double>::infinity());
  std::vector<std::string> seen;
  for (const auto& [key, list] : values) {
    const LimitGroup* group = FindLimitGroup(key);
    HMPC_THROW_UNLESS(group != nullptr,
                      "limits: unknown group \"" + key +
                          "\"; expected velocity, attitude_deg, rate_deg_s or flapping_deg");
    HMPC_THROW_UNLESS(std::find(seen.begin(), seen.end(), key) == seen.end(),
                      "limits." + key + " is given twice");
    seen.push_back(key);
    HMPC_THROW_UNLESS(list.size() == group->states.size(),
                      "limits." + key + " has " + std::to_string(list.size()) +
                          " values; expected " + std::to_string(group->states.size()));
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string name = group->states[k];
      const auto it = std::find(state_names.begin(), state_names.end(), name);
      HMPC_THROW_UNLESS(it != state_names.end(), "limits." + key + "[" + std::to_string(k) +
                                                     "] limits state '" + name +
                                                     "', which the model does not have");
      std::ostringstream value;
      value << list[k];
      HMPC_THROW_UNLESS(std::isfinite(list[k]) && list[k] > 0.0,
                        "limits." + key + "[" + std::to_string(k) + "] = " + value.str() +
                            "; must be finite and > 0");
      limits.bound[it - state_names.begin()] = list[k] * group->to_model_units;
    }
  }
  return limits;
}

std::optional<int> FirstViolatedState(const StateLimits& limits, const Eigen::VectorXd& x) {
  for (Eigen::Index i = 0; i < limits.bound.size(); ++i) {
    if (!(std::abs(x[i]) <= limits.bound[i])) return static_cast<int>(i);
  }
  return std::nullopt;
}

}  // namespace hmpc::mpc
