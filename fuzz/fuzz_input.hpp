#pragma once
// What a fuzz target may end with: a refusal the CLI turns into exit 2. Anything else escapes and
// libFuzzer reports it (with the sanitizers' crashes, hangs and leaks).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "staircase/core/errors.hpp"

namespace staircase::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class F>
void refused_or_read(F&& read) {
  try {
    read();
  } catch (const core::InputError&) {
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace staircase::fuzz
