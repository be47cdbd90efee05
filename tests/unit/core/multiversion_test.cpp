// The instruction-set level the multiversioned kernels run at, as `staircase bench dem` prints it.
#include "staircase/core/multiversion.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace staircase::core {
namespace {

TEST(Multiversion, NamesTheLevelTheKernelsRunAt) {
  const std::string level = kernel_level();
  const std::set<std::string> known{"x86-64-v4 (AVX-512)", "x86-64-v3 (AVX2, FMA)", "x86-64 (SSE2)",
                                    "native (-march=native build)", "single version"};
  EXPECT_TRUE(known.count(level)) << level;
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(STAIRCASE_NATIVE_BUILD)
  // The level is the best the CPU has: it has at least the one named.
  __builtin_cpu_init();
  if (level.rfind("x86-64-v4", 0) == 0) EXPECT_TRUE(__builtin_cpu_supports("avx512f"));
  if (level.rfind("x86-64-v3", 0) == 0) EXPECT_TRUE(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"));
#endif
}

}  // namespace
}  // namespace staircase::core
