// STAIRCASE_ASSERT: on in the Debug and RelWithDebInfo builds (it stops the program, naming the
// invariant and where it broke), off in Release (its condition is not even evaluated).
#include "staircase/core/assert.hpp"

#include <gtest/gtest.h>

namespace staircase {
namespace {

TEST(Assert, HoldingInvariantCostsNothingButItsCheck) {
  int evaluations = 0;
  STAIRCASE_ASSERT(++evaluations == 1, "counted once");
#if defined(STAIRCASE_ASSERTIONS)
  EXPECT_EQ(evaluations, 1);
#else
  EXPECT_EQ(evaluations, 0);  // compiled out: the condition is not evaluated
#endif
}

#if defined(STAIRCASE_ASSERTIONS)
TEST(AssertDeathTest, BrokenInvariantAbortsNamingItAndItsPlace) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const int count = 3;
  EXPECT_DEATH(STAIRCASE_ASSERT(count < 2, "at most one of them"),
               "internal invariant broken at .*assert_test.cpp:[0-9]+: at most one of them \\(count < 2\\)");
}
#endif

}  // namespace
}  // namespace staircase
