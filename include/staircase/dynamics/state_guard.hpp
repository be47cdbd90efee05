#pragma once
// The watchdog of the integration loops: a state that has left the numbers (a non-finite force,
// position or cell, or a grain that crossed more than the whole cell since the last neighbour
// build) cannot be integrated further, and nothing computed from it means anything. The loops
// throw StateBlowUp at once, naming the step, the grain and the quantity; a run ends on it as
// incomplete (exit code 3) instead of spending its step budget on NaN.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "staircase/state/system.hpp"

namespace staircase::dynamics {

class StateBlowUp : public std::runtime_error {
 public:
  StateBlowUp(const std::string& what, long long step) : std::runtime_error(what), step_(step) {}
  long long step() const { return step_; }

 private:
  long long step_;
};

// Throws StateBlowUp when the cell's lengths are not finite and positive.
template <int D>
void guard_cell(const state::System<D>& s);

// Throws StateBlowUp for grain g, quoting its position, velocity and force; `quantity` says what
// went wrong with it ("a force that is not finite", ...).
template <int D>
[[noreturn]] void report_blown_grain(const state::System<D>& s, std::uint32_t g, const std::string& quantity);

}  // namespace staircase::dynamics
