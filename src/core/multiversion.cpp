#include "staircase/core/multiversion.hpp"

namespace staircase::core {

const char* kernel_level() {
#if defined(STAIRCASE_NATIVE_BUILD)
  return "native (-march=native build)";
#elif defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  // The same test as the resolvers of target_clones.
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4 (AVX-512)";
  if (__builtin_cpu_supports("x86-64-v3")) return "x86-64-v3 (AVX2, FMA)";
  return "x86-64 (SSE2)";
#else
  return "single version";
#endif
}

}  // namespace staircase::core
