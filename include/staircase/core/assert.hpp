#pragma once
// STAIRCASE_ASSERT(condition, message): an invariant of our own code, never a check of the user's
// input (that throws core::InputError, in every build). Active where STAIRCASE_ASSERTIONS is
// defined, which the build does for Debug and RelWithDebInfo (the sanitizer build of CI is one);
// compiled out of Release, whose hot loops must not pay for it. The condition must have no side
// effect: it is not evaluated where the macro is off.

namespace staircase::core {

// Prints the condition, the message and where it failed to stderr, then aborts.
[[noreturn]] void assertion_failed(const char* condition, const char* message, const char* file, int line) noexcept;

}  // namespace staircase::core

#if defined(STAIRCASE_ASSERTIONS)
#define STAIRCASE_ASSERT(condition, message) \
  ((condition) ? static_cast<void>(0) : ::staircase::core::assertion_failed(#condition, message, __FILE__, __LINE__))
#else
#define STAIRCASE_ASSERT(condition, message) static_cast<void>(sizeof(condition))
#endif
