#include "staircase/core/assert.hpp"

#include <cstdio>
#include <cstdlib>

namespace staircase::core {

void assertion_failed(const char* condition, const char* message, const char* file, int line) noexcept {
  std::fprintf(stderr, "staircase: internal invariant broken at %s:%d: %s (%s)\n", file, line, message, condition);
  std::abort();
}

}  // namespace staircase::core
