#pragma once

/// @file
/// Argument checks shared by every hmpc library. They live in the lowest layer
/// (hmpc::geometry_types, Eigen only) so that geometry/, mpc/, planning/ and
/// scenarios/ can all use them without depending on each other.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hmpc::internal {

/// Throws std::invalid_argument("<function>: <condition> failed: <detail>").
[[noreturn]] inline void ThrowInvalidArgument(const char* function, const char* condition,
                                              const std::string& detail) {
  throw std::invalid_argument(std::string(function) + ": " + condition + " failed: " + detail);
}

/// Prints the broken invariant and aborts: for bugs in hmpc itself, never for caller input.
[[noreturn]] inline void AbortOnBrokenInvariant(const char* file, int line, const char* condition) {
  std::fprintf(stderr, "hmpc internal error at %s:%d: %s\n", file, line, condition);
  std::abort();
}

}  // namespace hmpc::internal

/// Throws std::invalid_argument unless `condition` holds. For checking what a
/// caller passed in: armed in every build type. `detail` (a std::string
/// expression) is evaluated only on failure.
#define HMPC_THROW_UNLESS(condition, detail)                                  \
  do {                                                                        \
    if (!(condition)) {                                                       \
      ::hmpc::internal::ThrowInvalidArgument(__func__, #condition, (detail)); \
    }                                                                         \
  } while (false)

/// Aborts with a message unless `condition` holds, in every build type. For
/// internal invariants only (a working set larger than n, say).
#define HMPC_DEMAND(condition)                                                  \
  do {                                                                          \
    if (!(condition)) {                                                         \
      ::hmpc::internal::AbortOnBrokenInvariant(__FILE__, __LINE__, #condition); \
    }                                                                           \
  } while (false)
