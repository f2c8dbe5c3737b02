#include "tests/test_utilities/random_miqp.h"

#include <algorithm>
#include <random>
#include <vector>

namespace hmpc::test {
namespace {

// Uniform in [lo, hi) from mt19937's raw 32-bit output: portable, unlike the
// standard distributions, whose algorithms are implementation-defined.
class Uniform {
 public:
  explicit Uniform(std::uint32_t seed) : engine_(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine_()) / 4294967296.0);
  }
  int Int(int lo, int hi) {  // in [lo, hi]
    return lo + static_cast<int>(engine_() % static_cast<std::uint32_t>(hi - lo + 1));
  }

 private:
  std::mt19937 engine_;
};

}  // namespace

RandomMiqpOptions RandomOptions(std::uint32_t seed, int max_binaries) {
  Uniform u(seed * 7919u + 17u);
  RandomMiqpOptions options;
  options.num_binaries = u.Int(1, max_binaries);
  options.num_continuous = u.Int(1, 5);
  options.num_rows = u.Int(0, 6);
  options.num_big_m_rows = u.Int(0, 2 * options.num_binaries);
  options.num_equalities = u.Int(0, 3) == 0 ? 1 : 0;
  options.binary_cost = u.Int(0, 2) != 0;
  options.tightness = u(0.0, 1.0);
  return options;
}

mpc::Miqp MakeRandomMiqp(std::uint32_t seed, const RandomMiqpOptions& options) {
  Uniform u(seed);
  const int nc = options.num_continuous;
  const int nb = options.num_binaries;
  const int n = nc + nb;

  // Interleave: each binary goes after a random number of continuous variables.
  std::vector<bool> is_binary(static_cast<size_t>(n), false);
  {
    std::vector<int> slots;
    for (int b = 0; b < nb; ++b) slots.push_back(u.Int(0, nc));
    std::sort(slots.begin(), slots.end());
    int position = 0;
    int c = 0;
    for (int b = 0; b <= nb; ++b) {
      const int until = b < nb ? slots[static_cast<size_t>(b)] : nc;
      while (c < until) {
        ++position;
        ++c;
      }
      if (b < nb) is_binary[static_cast<size_t>(position++)] = true;
    }
  }

  mpc::Miqp p;
  for (int i = 0; i < n; ++i) {
    if (is_binary[static_cast<size_t>(i)]) p.binary_indices.push_back(i);
  }

  // H = G Gᵀ + 0.1 I on the continuous part; G's binary rows are zero without binary cost.
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const bool zero = !options.binary_cost && is_binary[static_cast<size_t>(i)];
      G(i, j) = zero ? 0.0 : u(-1.0, 1.0);
    }
  }
  p.H = G * G.transpose();
  p.f.resize(n);
  for (int i = 0; i < n; ++i) {
    const bool binary = is_binary[static_cast<size_t>(i)];
    if (!binary) p.H(i, i) += 0.1;
    p.f[i] = binary && !options.binary_cost ? 0.0 : u(-3.0, 3.0);
  }
  p.constant = u(-1.0, 1.0);

  p.x_lower.resize(n);
  p.x_upper.resize(n);
  Eigen::VectorXd x_ref(n);
  for (int i = 0; i < n; ++i) {
    if (is_binary[static_cast<size_t>(i)]) {
      p.x_lower[i] = 0.0;
      p.x_upper[i] = 1.0;
      x_ref[i] = u.Int(0, 1);
    } else {
      const bool free = u.Int(0, 4) == 0;
      p.x_lower[i] = free ? -mpc::kInfinity : -3.0;
      p.x_upper[i] = free ? mpc::kInfinity : 3.0;
      x_ref[i] = u(-2.0, 2.0);
    }
  }

  const int m = options.num_rows + options.num_big_m_rows + options.num_equalities;
  p.A = Eigen::MatrixXd::Zero(m, n);
  p.lower.resize(m);
  p.upper.resize(m);
  int row = 0;
  const auto slack = [&] {
    return u(-options.tightness, 1.0);
  };
  for (int r = 0; r < options.num_rows; ++r, ++row) {
    for (int i = 0; i < n; ++i) p.A(row, i) = u(-1.0, 1.0);
    const double value = p.A.row(row).dot(x_ref);
    const int kind = u.Int(0, 2);  // upper only, lower only, both
    p.upper[row] = kind == 1 ? mpc::kInfinity : value + slack();
    p.lower[row] = kind == 0 ? -mpc::kInfinity : value - slack();
    if (p.lower[row] > p.upper[row]) std::swap(p.lower[row], p.upper[row]);
  }
  for (int r = 0; r < options.num_big_m_rows && nb > 0; ++r, ++row) {
    // a_cᵀx_c + M δ_j ≤ b + M: binds a_cᵀx_c ≤ b only when δ_j = 1.
    const int j = p.binary_indices[static_cast<size_t>(u.Int(0, nb - 1))];
    double continuous_value = 0.0;
    for (int i = 0; i < n; ++i) {
      if (is_binary[static_cast<size_t>(i)]) continue;
      p.A(row, i) = u(-1.0, 1.0);
      continuous_value += p.A(row, i) * x_ref[i];
    }
    const double big_m = 10.0;
    p.A(row, j) = big_m;
    const double b = continuous_value + (x_ref[j] > 0.5 ? slack() : u(-2.0, 1.0));
    p.upper[row] = b + big_m;
    p.lower[row] = -mpc::kInfinity;
  }
  for (int r = 0; r < options.num_equalities; ++r, ++row) {
    for (int i = 0; i < n; ++i) p.A(row, i) = u.Int(0, 1) == 0 ? 0.0 : u(-1.0, 1.0);
    if (nb > 0) p.A(row, p.binary_indices[static_cast<size_t>(u.Int(0, nb - 1))]) = u(0.5, 1.0);
    p.A(row, [&] {
      for (int i = 0; i < n; ++i) {
        if (!is_binary[static_cast<size_t>(i)]) return i;
      }
      return 0;
    }()) = 1.0;
    p.lower[row] = p.upper[row] = p.A.row(row).dot(x_ref);
  }
  if (m == 0) p.A.resize(0, n);
  return p;
}

}  // namespace hmpc::test
