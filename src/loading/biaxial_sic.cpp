#include "staircase/loading/biaxial_sic.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "staircase/dynamics/integrator.hpp"

namespace staircase::loading {

std::vector<std::pair<double, bool>> sic_load_program(const SicDef& def) {
  if (!(def.dq > 0.0) || !(def.max_q > 0.0)) throw std::invalid_argument("SIC: dq and max_q must be > 0");
  if (!(def.start_q >= 0.0) || !(def.start_q < def.max_q))
    throw std::invalid_argument("SIC: the start deviator must lie in [0, max_q)");
  const double span = def.max_q - def.start_q;
  if (!(span / def.dq < 1e9)) throw std::invalid_argument(fmt::format("SIC: (max_q - start_q) / dq = {:.3g} increments", span / def.dq));
  // Integer multiples of dq above start_q, so that no rounding accumulates along the path.
  std::vector<std::pair<double, bool>> program;
  auto load = [&](long long l) { return def.start_q + static_cast<double>(l) * def.dq; };
  long long level = 0;
  const long long top = static_cast<long long>(std::ceil(span / def.dq - 1e-9));
  std::size_t next_unload = 0;
  while (next_unload < def.unload_at.size() && def.unload_at[next_unload] <= def.start_q) ++next_unload;  // passed already
  while (level < top) {
    ++level;
    program.emplace_back(std::min(load(level), def.max_q), false);
    if (next_unload < def.unload_at.size() && load(level) >= def.unload_at[next_unload] - 1e-12 * def.dq) {
      ++next_unload;
      // In double first: an unload_by beyond any level (down to the start) must not overflow.
      const double down_levels = std::min(def.unload_by / def.dq, static_cast<double>(level));
      const long long down = std::max(1LL, static_cast<long long>(std::llround(down_levels)));
      const long long bottom = level - std::min(down, level);
      // Down to the bottom, and back up through the reversal level itself: every step is one dq.
      for (long long l = level - 1; l >= bottom; --l) program.emplace_back(load(l), true);
      for (long long l = bottom + 1; l <= level; ++l) program.emplace_back(load(l), false);
    }
  }
  return program;
}

template <int D>
SicOutcome run_sic_test(state::System<D>& s, const SicDef& def, const SicObserver<D>& on_equilibrium,
                        const dynamics::CheckObserver<D>& on_check, const SicCheckpointHook<D>& at_increment_end,
                        const SicProgress* resume_from) {
  const auto program = sic_load_program(def);
  SicOutcome out;
  for (int a = 0; a < D; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::stress;
    s.cell.driver[a].target_stress = def.pressure;
  }
  s.cell.driver[D - 1].target_stress = def.pressure + def.start_q;
  dynamics::RelaxationDef relax = def.relaxation;
  relax.criterion.reference_pressure = def.pressure;
  SicPoint point;
  point.q = def.start_q;
  out.last_equilibrium_q = def.start_q;
  if (resume_from) {
    if (resume_from->increment < 0 || static_cast<std::size_t>(resume_from->increment) > program.size())
      throw std::invalid_argument(fmt::format("SIC: cannot resume after increment {} of a program of {}",
                                              resume_from->increment, program.size()));
    point.increment = resume_from->increment;
    if (point.increment > 0) {
      out.increments = point.increment;
      out.last_equilibrium_q = program[static_cast<std::size_t>(point.increment) - 1].first;
      s.cell.driver[D - 1].target_stress = def.pressure + out.last_equilibrium_q;
    }
  } else {
    dynamics::prepare(s);
    on_equilibrium(s, point, dynamics::check_equilibrium(s, relax.criterion));
    if (at_increment_end) at_increment_end(s, SicProgress{point.increment});
  }
  for (std::size_t k = static_cast<std::size_t>(point.increment); k < program.size(); ++k) {
    const auto [q, unloading] = program[k];
    ++point.increment;
    point.q = q;
    point.unloading = unloading;
    s.cell.driver[D - 1].target_stress = def.pressure + q;
    const auto relaxed = dynamics::relax_to_equilibrium<D>(s, relax, on_check);
    point.relaxation_steps = relaxed.steps;
    point.peak_kinetic_energy = relaxed.peak_kinetic_energy;
    if (!relaxed.converged) {
      out.stalled = true;
      out.stalled_q = q;
      out.stalled_unloading = unloading;
      out.stalled_axial_strain = s.cell.strain()[D - 1];
      out.reason = fmt::format("increment {} (q/P = {:.6g}) did not reach equilibrium: {}", point.increment,
                               q / def.pressure, relaxed.reason);
      return out;
    }
    out.increments = point.increment;
    out.last_equilibrium_q = q;
    on_equilibrium(s, point, relaxed.last);
    if (def.max_axial_strain > 0.0 && s.cell.strain()[D - 1] >= def.max_axial_strain) {
      out.complete = true;
      out.reason = "sic_max_axial_strain reached";
      return out;
    }
    if (at_increment_end) at_increment_end(s, SicProgress{point.increment});
  }
  out.complete = true;
  out.reason = "max_q_over_p reached";
  return out;
}

template SicOutcome run_sic_test(state::System<2>&, const SicDef&, const SicObserver<2>&, const dynamics::CheckObserver<2>&,
                                 const SicCheckpointHook<2>&, const SicProgress*);
template SicOutcome run_sic_test(state::System<3>&, const SicDef&, const SicObserver<3>&, const dynamics::CheckObserver<3>&,
                                 const SicCheckpointHook<3>&, const SicProgress*);

}  // namespace staircase::loading
