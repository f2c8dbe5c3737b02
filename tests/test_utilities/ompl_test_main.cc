// main() for the tests that use OMPL: seeds OMPL once, before any test creates
// an OMPL object, and keeps its console output to warnings and errors.
// gtest_discover_tests runs every TEST in its own process, so each starts from
// this seed. (GuidePathPlanner::Plan() re-seeds from its settings anyway.)

#include <cstdint>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace {
constexpr std::uint_fast32_t kSeed = 20131;  // > 0: OMPL rejects 0
}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleMock(&argc, argv);
  ompl::RNG::setSeed(kSeed);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  return RUN_ALL_TESTS();
}
