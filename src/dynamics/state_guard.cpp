#include "staircase/dynamics/state_guard.hpp"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace staircase::dynamics {
namespace {

template <int D>
std::string components(const Vec<D>& v) {
  std::array<double, D> c{};
  for (int a = 0; a < D; ++a) c[a] = v[a];
  return fmt::format("({:.4g})", fmt::join(c, ", "));
}

}  // namespace

template <int D>
void guard_cell(const state::System<D>& s) {
  for (int a = 0; a < D; ++a) {
    const double length = s.cell.h(a, a);
    if (!(std::isfinite(length) && length > 0.0))
      throw StateBlowUp(fmt::format("the state blew up at step {}: the cell length along axis {} is {} (its rate {:.4g}); "
                                    "the time step is likely too long for the contact law or the boundary inertia",
                                    s.steps, a, length, s.cell.h_dot(a, a)),
                        s.steps);
  }
}

template <int D>
void report_blown_grain(const state::System<D>& s, std::uint32_t g, const std::string& quantity) {
  const auto& p = s.particles;
  throw StateBlowUp(fmt::format("the state blew up at step {}: grain {} has {} (position {}, velocity {}, force {}); "
                                "the time step is likely too long for the contact law",
                                s.steps, g, quantity, components<D>(p.position(g)), components<D>(p.velocity(g)),
                                components<D>(p.force(g))),
                    s.steps);
}

template void guard_cell(const state::System<2>&);
template void guard_cell(const state::System<3>&);
template void report_blown_grain(const state::System<2>&, std::uint32_t, const std::string&);
template void report_blown_grain(const state::System<3>&, std::uint32_t, const std::string&);

}  // namespace staircase::dynamics
