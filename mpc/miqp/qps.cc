#include "hmpc/mpc/miqp/qps.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {
namespace {

// ---------------------------------------------------------------- writing

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

std::string Sanitize(const std::string& name) {
  std::string out = name;
  for (char& ch : out) {
    if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r') ch = '_';
  }
  return out;
}

// The given names, sanitized, or prefix<i> for all if any is missing or repeated.
std::vector<std::string> Names(const std::vector<std::string>& given, int count,
                               const std::string& prefix) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  bool ok = static_cast<int>(given.size()) == count;
  for (int i = 0; ok && i < count; ++i) {
    std::string name = Sanitize(given[static_cast<std::size_t>(i)]);
    ok = !name.empty() && name[0] != '$' && seen.insert(name).second;
    out.push_back(std::move(name));
  }
  if (ok) return out;
  out.clear();
  for (int i = 0; i < count; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

// ---------------------------------------------------------------- reading

struct Line {
  int number = 0;
  std::vector<std::string> fields;
};

std::string Trim(const std::string& s) {
  const std::size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const std::size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> Split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string token;
  while (in >> token) out.push_back(token);
  return out;
}

// Fixed MPS fields (1-based columns): 2-3, 5-12, 15-22, 25-36, 40-47, 50-61.
std::vector<std::string> FixedFields(const std::string& s) {
  static constexpr int kBegin[6] = {2, 5, 15, 25, 40, 50};
  static constexpr int kEnd[6] = {3, 12, 22, 36, 47, 61};
  std::vector<std::string> out(6);
  for (int f = 0; f < 6; ++f) {
    const auto begin = static_cast<std::size_t>(kBegin[f] - 1);
    if (begin >= s.size()) break;
    out[static_cast<std::size_t>(f)] =
        Trim(s.substr(begin, static_cast<std::size_t>(kEnd[f] - kBegin[f] + 1)));
  }
  return out;
}

bool ParseNumber(const std::string& s, double* value) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

std::string Upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

enum class RowType { kN, kE, kL, kG };

class Reader {
 public:
  Reader(std::string source, MpsFormat format) : source_(std::move(source)), format_(format) {}

  Miqp Read(const std::string& text);

 private:
  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw QpsError(source_ + ":" + std::to_string(line) + ": " + what);
  }
  double Number(const Line& line, const std::string& s) const {
    double v = 0.0;
    if (!ParseNumber(s, &v) || !std::isfinite(v))
      Fail(line.number, "'" + s + "' is not a finite number");
    return v;
  }
  int Column(const Line& line, const std::string& name) const {
    const auto it = column_index_.find(name);
    if (it == column_index_.end()) Fail(line.number, "unknown column '" + name + "'");
    return it->second;
  }
  // Row index (−1 for the objective row).
  int RowOf(const Line& line, const std::string& name) const {
    if (name == objective_name_) return -1;
    const auto it = row_index_.find(name);
    if (it == row_index_.end()) Fail(line.number, "unknown row '" + name + "'");
    return it->second;
  }
  // (row name, value) pairs of an RHS / RANGES / COLUMNS-like line, after the
  // leading names; `pairs_from` is the field where the pairs start.
  std::vector<std::pair<std::string, std::string>> Pairs(const Line& line,
                                                         std::size_t pairs_from) const;

  void Rows(const Line& line);
  void Columns(const Line& line);
  void RhsOrRanges(const Line& line, bool rhs);
  void Bounds(const Line& line);
  void Quadratic(const Line& line, bool full_matrix);

  std::string source_;
  MpsFormat format_;
  std::string objective_name_;
  std::vector<std::string> row_names_;
  std::vector<RowType> row_types_;
  std::unordered_map<std::string, int> row_index_;
  std::vector<std::string> column_names_;
  std::unordered_map<std::string, int> column_index_;
  std::vector<bool> integer_;
  std::vector<std::map<int, double>> a_columns_;  // per column: row → value
  std::vector<double> objective_;
  std::vector<double> rhs_, range_;
  std::vector<bool> has_range_;
  double objective_rhs_ = 0.0;
  std::vector<double> lower_, upper_;
  std::vector<bool> lower_given_, bound_given_;
  std::map<std::pair<int, int>, double> quadratic_;
  bool in_integer_block_ = false;
  bool has_quadobj_ = false, has_qmatrix_ = false;
  std::string rhs_set_, range_set_, bound_set_;
  std::string current_column_;
};

std::vector<std::pair<std::string, std::string>> Reader::Pairs(const Line& line,
                                                               std::size_t pairs_from) const {
  std::vector<std::pair<std::string, std::string>> out;
  const std::vector<std::string>& f = line.fields;
  for (std::size_t i = pairs_from; i < f.size(); i += 2) {
    if (f[i].empty() && (i + 1 >= f.size() || f[i + 1].empty())) continue;  // fixed: no 2nd pair
    if (i + 1 >= f.size() || f[i + 1].empty()) Fail(line.number, "row '" + f[i] + "' has no value");
    out.emplace_back(f[i], f[i + 1]);
  }
  return out;
}

void Reader::Rows(const Line& line) {
  const std::vector<std::string>& f = line.fields;
  std::string type, name;
  if (format_ == MpsFormat::kFixed) {
    type = f[0];
    name = f[1];
  } else {
    if (f.size() != 2) Fail(line.number, "a ROWS line needs a type and a name");
    type = f[0];
    name = f[1];
  }
  type = Upper(type);
  if (name.empty()) Fail(line.number, "a row needs a name");
  if (name == objective_name_ || row_index_.count(name) > 0) {
    Fail(line.number, "row '" + name + "' is defined twice");
  }
  RowType t;
  if (type == "N") {
    if (objective_name_.empty()) {
      objective_name_ = name;
      return;
    }
    t = RowType::kN;  // a further N row: a free row
  } else if (type == "E") {
    t = RowType::kE;
  } else if (type == "L") {
    t = RowType::kL;
  } else if (type == "G") {
    t = RowType::kG;
  } else {
    Fail(line.number, "row type '" + type + "' is not one of N, E, L, G");
  }
  row_index_[name] = static_cast<int>(row_names_.size());
  row_names_.push_back(name);
  row_types_.push_back(t);
  rhs_.push_back(0.0);
  range_.push_back(0.0);
  has_range_.push_back(false);
}

void Reader::Columns(const Line& line) {
  const std::vector<std::string>& f = line.fields;
  // A marker line: name 'MARKER' 'INTORG' | 'INTEND' (fixed: fields 2, 3, 5).
  const bool fixed = format_ == MpsFormat::kFixed;
  const std::string marker = fixed ? f[2] : (f.size() >= 2 ? f[1] : "");
  if (marker == "'MARKER'") {
    const std::string kind = fixed ? f[4] : (f.size() >= 3 ? f[2] : "");
    if (kind == "'INTORG'") {
      in_integer_block_ = true;
    } else if (kind == "'INTEND'") {
      in_integer_block_ = false;
    } else {
      Fail(line.number, "marker '" + kind + "' is not 'INTORG' or 'INTEND'");
    }
    return;
  }
  const std::string name = fixed ? f[1] : f[0];
  if (name.empty()) Fail(line.number, "a COLUMNS line needs a column name");
  if (!fixed && f.size() != 3 && f.size() != 5) {
    Fail(line.number, "a COLUMNS line needs a column and one or two (row, value) pairs");
  }
  int column;
  const auto it = column_index_.find(name);
  if (it == column_index_.end()) {
    column = static_cast<int>(column_names_.size());
    column_index_[name] = column;
    column_names_.push_back(name);
    integer_.push_back(in_integer_block_);
    a_columns_.emplace_back();
    objective_.push_back(0.0);
    lower_.push_back(0.0);
    upper_.push_back(kInfinity);
    lower_given_.push_back(false);
    bound_given_.push_back(false);
  } else {
    column = it->second;
    if (name != current_column_) Fail(line.number, "column '" + name + "' is not contiguous");
  }
  current_column_ = name;
  for (const auto& [row_name, value_text] : Pairs(line, fixed ? 2 : 1)) {
    const double value = Number(line, value_text);
    const int row = RowOf(line, row_name);
    if (row < 0) {
      objective_[static_cast<std::size_t>(column)] += value;
      continue;
    }
    auto& entries = a_columns_[static_cast<std::size_t>(column)];
    if (entries.count(row) > 0) {
      Fail(line.number, "column '" + name + "' has two entries in row '" + row_name + "'");
    }
    entries[row] = value;
  }
}

void Reader::RhsOrRanges(const Line& line, bool rhs) {
  const std::vector<std::string>& f = line.fields;
  std::string set;
  std::size_t from;
  if (format_ == MpsFormat::kFixed) {
    set = f[1];
    from = 2;
  } else {
    // An odd count has a set name first (set row value [row value]).
    if (f.size() < 2 || f.size() > 5) Fail(line.number, "expected [set] row value [row value]");
    if (f.size() % 2 == 1) {
      set = f[0];
      from = 1;
    } else {
      from = 0;
    }
  }
  std::string& known = rhs ? rhs_set_ : range_set_;
  if (known.empty()) known = set.empty() ? std::string(" ") : set;
  if (known != (set.empty() ? std::string(" ") : set)) {
    Fail(line.number, std::string("a second ") + (rhs ? "RHS" : "RANGES") + " set '" + set +
                          "' is not supported");
  }
  for (const auto& [row_name, value_text] : Pairs(line, from)) {
    const double value = Number(line, value_text);
    const int row = RowOf(line, row_name);
    if (rhs) {
      if (row < 0) {
        objective_rhs_ = value;
      } else {
        rhs_[static_cast<std::size_t>(row)] = value;
      }
      continue;
    }
    if (row < 0) Fail(line.number, "RANGES on the objective row");
    if (row_types_[static_cast<std::size_t>(row)] == RowType::kN) {
      Fail(line.number, "RANGES on the free row '" + row_name + "'");
    }
    if (has_range_[static_cast<std::size_t>(row)]) {
      Fail(line.number, "row '" + row_name + "' has two RANGES");
    }
    has_range_[static_cast<std::size_t>(row)] = true;
    range_[static_cast<std::size_t>(row)] = value;
  }
}

void Reader::Bounds(const Line& line) {
  const std::vector<std::string>& f = line.fields;
  if (f.empty()) return;
  const std::string type = Upper(f[0]);
  const bool needs_value = type == "UP" || type == "LO" || type == "FX";
  const bool no_value = type == "FR" || type == "MI" || type == "PL";
  if (!needs_value && !no_value && type != "BV") {
    Fail(line.number, "bound type '" + type +
                          "' is not supported (supported: UP LO FX FR MI PL BV; integer "
                          "bounds LI/UI and semi-continuous SC are not)");
  }
  std::string set, column_name, value_text;
  if (format_ == MpsFormat::kFixed) {
    set = f[1];
    column_name = f[2];
    value_text = f[3];
  } else {
    std::vector<std::string> rest(f.begin() + 1, f.end());
    bool has_set;
    if (needs_value) {
      has_set = rest.size() == 3;
      if (rest.size() != 2 && rest.size() != 3)
        Fail(line.number, "expected " + type + " [set] column value");
    } else if (no_value) {
      has_set = rest.size() == 2;
      if (rest.size() != 1 && rest.size() != 2)
        Fail(line.number, "expected " + type + " [set] column");
    } else {  // BV [set] column [value]
      double ignored = 0.0;
      if (rest.size() == 3) {
        has_set = true;
      } else if (rest.size() == 2) {
        has_set = !(column_index_.count(rest[0]) > 0 && ParseNumber(rest[1], &ignored));
      } else if (rest.size() == 1) {
        has_set = false;
      } else {
        Fail(line.number, "expected BV [set] column [value]");
      }
    }
    std::size_t i = 0;
    if (has_set) set = rest[i++];
    column_name = rest[i++];
    if (i < rest.size()) value_text = rest[i];
  }
  if (bound_set_.empty()) bound_set_ = set.empty() ? std::string(" ") : set;
  if (bound_set_ != (set.empty() ? std::string(" ") : set)) {
    Fail(line.number, "a second BOUNDS set '" + set + "' is not supported");
  }
  const int j = Column(line, column_name);
  const auto k = static_cast<std::size_t>(j);
  bound_given_[k] = true;
  if (type == "UP") {
    upper_[k] = Number(line, value_text);
    if (upper_[k] < 0.0 && !lower_given_[k]) lower_[k] = -kInfinity;  // CPLEX/HiGHS rule
  } else if (type == "LO") {
    lower_[k] = Number(line, value_text);
    lower_given_[k] = true;
  } else if (type == "FX") {
    lower_[k] = upper_[k] = Number(line, value_text);
    lower_given_[k] = true;
  } else if (type == "FR") {
    lower_[k] = -kInfinity;
    upper_[k] = kInfinity;
    lower_given_[k] = true;
  } else if (type == "MI") {
    lower_[k] = -kInfinity;
    lower_given_[k] = true;
  } else if (type == "PL") {
    upper_[k] = kInfinity;
  } else {  // BV
    if (!value_text.empty()) (void)Number(line, value_text);
    lower_[k] = 0.0;
    upper_[k] = 1.0;
    lower_given_[k] = true;
    integer_[k] = true;
  }
}

void Reader::Quadratic(const Line& line, bool full_matrix) {
  const std::vector<std::string>& f = line.fields;
  std::string a, b, value_text;
  if (format_ == MpsFormat::kFixed) {
    a = f[1];
    b = f[2];
    value_text = f[3];
  } else {
    if (f.size() != 3) Fail(line.number, "expected column column value");
    a = f[0];
    b = f[1];
    value_text = f[2];
  }
  const int i = Column(line, a);
  const int j = Column(line, b);
  const double value = Number(line, value_text);
  if (full_matrix) {
    if (quadratic_.count({i, j}) > 0)
      Fail(line.number, "QMATRIX entry (" + a + ", " + b + ") given twice");
    quadratic_[{i, j}] = value;
    return;
  }
  const std::pair<int, int> key{std::max(i, j), std::min(i, j)};
  if (quadratic_.count(key) > 0) {
    Fail(line.number,
         "QUADOBJ entry (" + a + ", " + b + ") given twice (QUADOBJ lists one triangle of H)");
  }
  quadratic_[key] = value;
}

Miqp Reader::Read(const std::string& text) {
  std::istringstream in(text);
  std::string raw;
  std::string section;
  int number = 0;
  bool ended = false;
  while (std::getline(in, raw)) {
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (Trim(raw).empty() || raw[0] == '*') continue;
    if (ended) Fail(number, "text after ENDATA");
    if (raw[0] != ' ' && raw[0] != '\t') {  // a section header
      const std::vector<std::string> words = Split(raw);
      section = Upper(words[0]);
      if (section == "NAME" || section == "ROWS" || section == "COLUMNS" || section == "RHS" ||
          section == "RANGES" || section == "BOUNDS") {
        if (section == "COLUMNS" && objective_name_.empty() && row_names_.empty()) {
          // Allowed: a problem without rows.
        }
        continue;
      }
      if (section == "QUADOBJ" || section == "QMATRIX") {
        if ((section == "QUADOBJ" && has_qmatrix_) || (section == "QMATRIX" && has_quadobj_)) {
          Fail(number, "both QUADOBJ and QMATRIX are given");
        }
        (section == "QUADOBJ" ? has_quadobj_ : has_qmatrix_) = true;
        continue;
      }
      if (section == "OBJSENSE") {
        if (words.size() > 1 && Upper(words[1]).rfind("MAX", 0) == 0) {
          Fail(number, "OBJSENSE MAX is not supported (Miqp minimizes)");
        }
        continue;
      }
      if (section == "ENDATA") {
        ended = true;
        continue;
      }
      Fail(number, "section '" + words[0] +
                       "' is not supported (supported: NAME ROWS COLUMNS RHS RANGES BOUNDS "
                       "QUADOBJ QMATRIX OBJSENSE ENDATA)");
    }
    Line line;
    line.number = number;
    line.fields = format_ == MpsFormat::kFixed ? FixedFields(raw) : Split(raw);
    if (section == "ROWS") {
      Rows(line);
    } else if (section == "COLUMNS") {
      Columns(line);
    } else if (section == "RHS") {
      RhsOrRanges(line, true);
    } else if (section == "RANGES") {
      RhsOrRanges(line, false);
    } else if (section == "BOUNDS") {
      Bounds(line);
    } else if (section == "QUADOBJ" || section == "QMATRIX") {
      Quadratic(line, section == "QMATRIX");
    } else if (section == "OBJSENSE") {
      const std::string sense = Upper(Trim(raw));
      if (sense.rfind("MAX", 0) == 0)
        Fail(number, "OBJSENSE MAX is not supported (Miqp minimizes)");
      if (sense.rfind("MIN", 0) != 0)
        Fail(number, "OBJSENSE '" + Trim(raw) + "' is not MIN or MAX");
    } else {
      Fail(number, "data line outside a section");
    }
  }
  if (!ended) Fail(number, "missing ENDATA");
  if (in_integer_block_) Fail(number, "MARKER 'INTORG' without 'INTEND'");

  const int n = static_cast<int>(column_names_.size());
  const int m = static_cast<int>(row_names_.size());
  Miqp q;
  q.H = Eigen::MatrixXd::Zero(n, n);
  q.f = Eigen::VectorXd::Zero(n);
  q.A = Eigen::MatrixXd::Zero(m, n);
  q.lower.resize(m);
  q.upper.resize(m);
  q.x_lower.resize(n);
  q.x_upper.resize(n);
  q.constant = -objective_rhs_;
  for (int j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    q.f[j] = objective_[k];
    for (const auto& [row, value] : a_columns_[k]) q.A(row, j) = value;
    q.x_lower[j] = lower_[k];
    q.x_upper[j] = upper_[k];
    if (!integer_[k]) continue;
    const bool binary = (lower_[k] == 0.0 || lower_[k] == 1.0) &&
                        (upper_[k] == 0.0 || upper_[k] == 1.0) && lower_[k] <= upper_[k];
    if (!bound_given_[k]) {
      Fail(number, "integer column '" + column_names_[k] +
                       "' has no bounds; its default upper bound differs between solvers (1 or "
                       "+inf); give BV (only binaries are supported)");
    }
    if (!binary) {
      std::ostringstream out;
      out << "integer column '" << column_names_[k] << "' has bounds [" << lower_[k] << ", "
          << upper_[k] << "]; only binaries ([0, 1], or fixed at 0 or 1) are supported";
      Fail(number, out.str());
    }
    q.binary_indices.push_back(j);
  }
  for (const auto& [key, value] : quadratic_) {
    q.H(key.first, key.second) = value;
    if (!has_qmatrix_) q.H(key.second, key.first) = value;
  }
  if (has_qmatrix_ && !q.H.isApprox(q.H.transpose(), 0.0)) {
    Fail(number, "QMATRIX is not symmetric");
  }
  for (int r = 0; r < m; ++r) {
    const auto k = static_cast<std::size_t>(r);
    const double rhs = rhs_[k];
    const double range = std::abs(range_[k]);
    switch (row_types_[k]) {
      case RowType::kN:
        q.lower[r] = -kInfinity;
        q.upper[r] = kInfinity;
        break;
      case RowType::kE:
        q.lower[r] = rhs;
        q.upper[r] = rhs;
        if (has_range_[k] && range_[k] > 0.0) q.upper[r] = rhs + range;
        if (has_range_[k] && range_[k] < 0.0) q.lower[r] = rhs - range;
        break;
      case RowType::kL:
        q.lower[r] = has_range_[k] ? rhs - range : -kInfinity;
        q.upper[r] = rhs;
        break;
      case RowType::kG:
        q.lower[r] = rhs;
        q.upper[r] = has_range_[k] ? rhs + range : kInfinity;
        break;
    }
  }
  q.variable_names = column_names_;
  q.row_names = row_names_;
  return q;
}

}  // namespace

std::string WriteQps(const Miqp& problem, const std::string& name) {
  CheckShapes(problem);
  if (const std::optional<std::string> error = FindDataError(problem)) {
    HMPC_THROW_UNLESS(false, "WriteQps: " + *error);
  }
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  const std::vector<std::string> columns = Names(problem.variable_names, n, "x");
  const std::vector<std::string> rows = Names(problem.row_names, m, "r");
  std::string objective = "obj";
  const std::set<std::string> row_set(rows.begin(), rows.end());
  while (row_set.count(objective) > 0) objective += "_";
  std::vector<bool> is_binary(static_cast<std::size_t>(n), false);
  for (const int j : problem.binary_indices) is_binary[static_cast<std::size_t>(j)] = true;

  std::ostringstream out;
  out << "* " << Sanitize(name) << ": MIQP written by hmpc (mpc/miqp/qps.h)\n"
      << "* minimize 1/2 x'Hx + f'x + constant; QUADOBJ holds H (lower triangle)\n"
      << "* objective constant = " << Format(problem.constant)
      << " (the objective row's RHS holds its negation)\n"
      << "* " << n << " columns (" << problem.num_binaries() << " binary), " << m << " rows\n";
  out << "NAME " << Sanitize(name) << "\n";
  out << "ROWS\n N " << objective << "\n";
  // A ranged row is written as L (rhs = upper, lower = rhs − R) or as G (rhs =
  // lower, upper = rhs + R), whichever gives back both ends exactly in double.
  std::vector<bool> ranged_as_g(static_cast<std::size_t>(m), false);
  for (int r = 0; r < m; ++r) {
    const double lo = problem.lower[r], up = problem.upper[r];
    const bool ranged = lo != up && std::isfinite(lo) && std::isfinite(up);
    const bool as_g = ranged && up - (up - lo) != lo && lo + (up - lo) == up;
    ranged_as_g[static_cast<std::size_t>(r)] = as_g;
    const char* type = "L";
    if (lo == up) {
      type = "E";
    } else if (std::isinf(lo) && std::isinf(up)) {
      type = "N";
    } else if (std::isinf(up) || as_g) {
      type = "G";
    }
    out << " " << type << " " << rows[static_cast<std::size_t>(r)] << "\n";
  }
  out << "COLUMNS\n";
  bool in_block = false;
  for (int j = 0; j < n; ++j) {
    const bool binary = is_binary[static_cast<std::size_t>(j)];
    if (binary != in_block) {
      out << "    MARKER 'MARKER' " << (binary ? "'INTORG'" : "'INTEND'") << "\n";
      in_block = binary;
    }
    const std::string& column = columns[static_cast<std::size_t>(j)];
    bool written = false;
    if (problem.f[j] != 0.0) {
      out << "    " << column << " " << objective << " " << Format(problem.f[j]) << "\n";
      written = true;
    }
    for (int r = 0; r < m; ++r) {
      if (problem.A(r, j) == 0.0) continue;
      out << "    " << column << " " << rows[static_cast<std::size_t>(r)] << " "
          << Format(problem.A(r, j)) << "\n";
      written = true;
    }
    if (!written) out << "    " << column << " " << objective << " 0\n";  // declares the column
  }
  if (in_block) out << "    MARKER 'MARKER' 'INTEND'\n";
  out << "RHS\n";
  if (problem.constant != 0.0)
    out << "    RHS " << objective << " " << Format(-problem.constant) << "\n";
  std::ostringstream ranges;
  for (int r = 0; r < m; ++r) {
    const double lo = problem.lower[r], up = problem.upper[r];
    double rhs = 0.0;
    if (lo == up || std::isinf(up) || ranged_as_g[static_cast<std::size_t>(r)]) {
      rhs = std::isinf(lo) ? 0.0 : lo;
    } else {
      rhs = up;
    }
    if (rhs != 0.0)
      out << "    RHS " << rows[static_cast<std::size_t>(r)] << " " << Format(rhs) << "\n";
    if (lo != up && std::isfinite(lo) && std::isfinite(up)) {
      ranges << "    RNG " << rows[static_cast<std::size_t>(r)] << " " << Format(up - lo) << "\n";
    }
  }
  if (!ranges.str().empty()) out << "RANGES\n" << ranges.str();
  out << "BOUNDS\n";
  for (int j = 0; j < n; ++j) {
    const std::string& column = columns[static_cast<std::size_t>(j)];
    const double lo = problem.x_lower[j], up = problem.x_upper[j];
    if (is_binary[static_cast<std::size_t>(j)]) {
      if (lo == 0.0 && up == 1.0) {
        out << " BV BND " << column << "\n";
      } else {
        out << " FX BND " << column << " " << Format(lo) << "\n";  // a fixed binary
      }
      continue;
    }
    if (lo == up) {
      out << " FX BND " << column << " " << Format(lo) << "\n";
    } else if (std::isinf(lo) && std::isinf(up)) {
      out << " FR BND " << column << "\n";
    } else {
      if (std::isinf(lo)) {
        out << " MI BND " << column << "\n";
      } else if (lo != 0.0 || std::isfinite(up)) {
        out << " LO BND " << column << " " << Format(lo) << "\n";
      }
      if (std::isfinite(up)) out << " UP BND " << column << " " << Format(up) << "\n";
    }
  }
  bool header = false;
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      if (problem.H(i, j) == 0.0) continue;
      if (!header) out << "QUADOBJ\n";
      header = true;
      out << "    " << columns[static_cast<std::size_t>(i)] << " "
          << columns[static_cast<std::size_t>(j)] << " " << Format(problem.H(i, j)) << "\n";
    }
  }
  out << "ENDATA\n";
  return out.str();
}

void WriteQpsFile(const Miqp& problem, const std::string& path, const std::string& name) {
  const std::string text = WriteQps(problem, name);
  std::ofstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot be opened for writing");
  file << text;
  if (!file.flush()) throw std::runtime_error(path + ": write failed");
}

Miqp ReadQps(const std::string& text, const std::string& source, MpsFormat format) {
  Reader reader(source, format);
  return reader.Read(text);
}

Miqp ReadQpsFile(const std::string& path, MpsFormat format) {
  std::ifstream file(path);
  if (!file) throw QpsError(path + ":0: cannot be opened");
  std::ostringstream text;
  text << file.rdbuf();
  return ReadQps(text.str(), path, format);
}

}  // namespace hmpc::mpc
