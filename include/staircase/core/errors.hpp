#pragma once
// The one error type of the readers: a file the user gave us is wrong. The message names the file,
// the line (or key), the offending value and what was expected, so that the user can fix the file
// without reading our code. The CLI maps it to exit code 2; failures of the machine (a disk that is
// full, a folder that cannot be written) stay std::system_error.
#include <stdexcept>

namespace staircase::core {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace staircase::core
