#pragma once

/// @file
/// A global operator new that counts, for the tests that prove a Solve()
/// allocates nothing. Link tests/test_utilities/counting_new.cc into exactly
/// the test executable that needs it (it replaces the global operators there).

namespace hmpc::test {

/// Calls of the global operator new (all forms) so far in this process.
[[nodiscard]] long AllocationCount();

}  // namespace hmpc::test
