#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "hmpc/scenarios/internal/loader_rules.h"

namespace hmpc::scenarios::internal {

std::string Compose(const std::string& source, int line, const std::string& key,
                    const std::string& rule) {
  std::string out;
  if (!source.empty()) {
    out += source;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  if (!key.empty()) out += key + ": ";
  out += rule;
  return out;
}

std::string FormatNumber(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += FormatNumber(v[i]);
  }
  return out + "]";
}

std::string Quote(std::string_view text) {
  std::string out = "\"";
  const std::size_t shown = std::min(text.size(), kMaxShownChars);
  for (std::size_t i = 0; i < shown; ++i) {
    const char c = text[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += (c == '\n') ? "\\n" : "?";  // keep the message on one line
    } else {
      out += c;
    }
  }
  if (shown < text.size()) out += "...";
  return out + "\"";
}

std::string JoinNames(const std::vector<std::string>& names, const std::string& prefix) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += prefix + names[i];
  }
  return out;
}

RawValue ToRaw(const YAML::Node& node) {
  RawValue value;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      value.kind = RawValue::Kind::kScalar;
      value.text = node.Scalar();
      // yaml-cpp tags a quoted scalar "!"; a plain one "?".
      value.quoted = node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str";
      break;
    case YAML::NodeType::Sequence:
      value.kind = RawValue::Kind::kList;
      break;
    case YAML::NodeType::Map:
      value.kind = RawValue::Kind::kMap;
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      value.kind = RawValue::Kind::kNull;
      break;
  }
  return value;
}

std::string Got(const RawValue& value, bool quote_plain) {
  switch (value.kind) {
    case RawValue::Kind::kNull:
      return "null";
    case RawValue::Kind::kMap:
      return "a map";
    case RawValue::Kind::kList:
      return "a list";
    case RawValue::Kind::kScalar:
      break;
  }
  if (value.quoted || quote_plain || value.text.empty() || value.text.size() > kMaxShownChars) {
    return Quote(value.text);
  }
  for (const char c : value.text) {
    if (static_cast<unsigned char>(c) < 0x20) return Quote(value.text);
  }
  return value.text;
}

bool IsPlainScalar(const RawValue& value) {
  return value.kind == RawValue::Kind::kScalar && !value.quoted;
}

bool IsOneOf(std::string_view text, std::initializer_list<std::string_view> spellings) {
  return std::find(spellings.begin(), spellings.end(), text) != spellings.end();
}

Rule ReadNumber(const RawValue& value, double* out) {
  const std::string must = "must be a number (got " + Got(value, false) + ")";
  if (!IsPlainScalar(value)) return must;
  std::string_view text = value.text;
  if (IsOneOf(text, {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF",
                     ".nan", ".NaN", ".NAN"})) {
    return "must be finite (got " + value.text + ")";
  }
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // from_chars takes no '+'
  // from_chars also reads "inf", "nan" and "infinity", which YAML reads as strings.
  const std::size_t first_digit = (!text.empty() && text.front() == '-') ? 1 : 0;
  if (text.size() <= first_digit ||
      !(std::isdigit(static_cast<unsigned char>(text[first_digit])) || text[first_digit] == '.')) {
    return must;
  }
  double parsed = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, parsed, std::chars_format::general);
  if (error == std::errc::result_out_of_range) {
    return "must be a finite number within the range of a double (got " + Got(value, false) + ")";
  }
  if (error != std::errc() || ptr != end) return must;
  if (!std::isfinite(parsed)) return "must be finite (got " + value.text + ")";
  *out = parsed;
  return std::nullopt;
}

Rule ReadNumberAbove(const RawValue& value, double limit, bool allow_equal, double* out) {
  double parsed = 0.0;
  if (Rule broken = ReadNumber(value, &parsed)) return broken;
  if (allow_equal ? !(parsed >= limit) : !(parsed > limit)) {
    return std::string("must be ") + (allow_equal ? ">= " : "> ") + FormatNumber(limit) + " (got " +
           value.text + ")";
  }
  *out = parsed;
  return std::nullopt;
}

Rule ReadPositive(const RawValue& value, double* out) {
  return ReadNumberAbove(value, 0.0, false, out);
}
Rule ReadNonNegative(const RawValue& value, double* out) {
  return ReadNumberAbove(value, 0.0, true, out);
}

Rule ReadInteger(const RawValue& value, std::int64_t min, std::int64_t max, bool show_max,
                 std::int64_t* out) {
  const std::string full_range = "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const std::string range = show_max ? full_range : ">= " + std::to_string(min);
  const std::string must = "must be an integer " + range + " (got " + Got(value, false) + ")";
  if (!IsPlainScalar(value)) return must;
  std::string_view text = value.text;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const std::size_t first_digit = (!text.empty() && text.front() == '-') ? 1 : 0;
  if (text.size() <= first_digit) return must;
  for (std::size_t i = first_digit; i < text.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return must;
  }
  std::int64_t parsed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, parsed);
  if (error == std::errc::result_out_of_range) {
    return "must be an integer " + full_range + " (got " + value.text + ")";
  }
  if (error != std::errc() || ptr != end) return must;
  if (parsed < min) return must;
  if (parsed > max) return "must be an integer " + full_range + " (got " + value.text + ")";
  *out = parsed;
  return std::nullopt;
}

Rule ReadBool(const RawValue& value, bool* out) {
  if (IsPlainScalar(value)) {
    if (IsOneOf(value.text, {"true", "True", "TRUE"})) {
      *out = true;
      return std::nullopt;
    }
    if (IsOneOf(value.text, {"false", "False", "FALSE"})) {
      *out = false;
      return std::nullopt;
    }
  }
  return "must be true or false (got " + Got(value, true) + ")";
}

}  // namespace hmpc::scenarios::internal
