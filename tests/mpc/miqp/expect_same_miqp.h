#pragma once

// Two Miqps equal entry for entry (exact: for a round trip through a writer
// that prints every digit, or two builds of one problem), shared by the QPS
// tests and the builder's tests.

#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::test {

inline void ExpectSameMiqp(const mpc::Miqp& a, const mpc::Miqp& b) {
  ASSERT_EQ(a.num_variables(), b.num_variables());
  ASSERT_EQ(a.num_constraints(), b.num_constraints());
  EXPECT_EQ(a.H, b.H);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.constant, b.constant);
  EXPECT_EQ(a.A, b.A);
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_EQ(a.x_lower, b.x_lower);
  EXPECT_EQ(a.x_upper, b.x_upper);
  EXPECT_EQ(a.binary_indices, b.binary_indices);
}

}  // namespace hmpc::test
