#include "staircase/prep/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/prep/unit_random.hpp"

namespace staircase::prep {

SampleState parse_sample_state(std::string_view text) {
  if (text == "frictionless") return SampleState::frictionless;
  if (text == "A") return SampleState::A;
  if (text == "C") return SampleState::C;
  if (text == "D") return SampleState::D;
  throw core::InputError(fmt::format("sample.state = \"{}\": expected \"frictionless\", \"A\", \"C\" or \"D\"", text));
}

std::string_view to_string(SampleState state) {
  switch (state) {
    case SampleState::frictionless: return "frictionless";
    case SampleState::A: return "A";
    case SampleState::C: return "C";
    case SampleState::D: return "D";
  }
  return "?";
}

namespace {

// Default equilibrium tolerances of the frictionless stages (sample.frictionless_tolerance = 0).
// Near jamming a frictionless packing of monodisperse beads under stress control keeps
// rearranging: 4000 beads at 10 kPa still had forces of 5e-3 to 1e-1 P a^2 after 220 to 290 k
// steps and did not reach 1e-2 in 218 k, while 3e-2 was reached after about 100 k steps. Friction then freezes the packing,
// and the frictional compression brings it to the test's tolerance with z* near 6 and phi near
// 0.634 (4000 beads at 100 kPa; 1e-4 gave 6.11 and 0.636 on 1000 beads, in twice the steps).
constexpr double kJammedStateTolerance = 3e-2;
// State C only needs a dense packing to dilate and agitate: the jammed state of the servo will do.
constexpr double kDenseStateTolerance = 0.5;

// One compression stage; false (with the outcome filled) when it did not reach equilibrium.
template <int D>
bool compress_stage(state::System<D>& s, const ProtocolDef& def, double pressure, bool skip_strain_driven,
                    std::string_view prefix, const dynamics::StageObserver<D>& observer, ProtocolOutcome& out) {
  dynamics::CompressionDef c = def.compression;
  c.pressure = pressure;
  if (c.strain_rate == 0.0) c.strain_rate = def.inertial_number * def.inertial_rate_scale * std::sqrt(pressure);
  c.skip_strain_driven = skip_strain_driven;
  if (s.contact.friction_coefficient == 0.0) c.pressure_control = def.frictionless_control;
  const auto stage = dynamics::compress_isotropically<D>(
      s, c, [&](state::System<D>& sys, std::string_view name, const dynamics::EquilibriumReport& r) {
        if (observer) observer(sys, fmt::format("{}{}", prefix, name), r);
      });
  out.last = stage.last;
  out.converged = stage.converged;
  out.reason = stage.converged ? "equilibrium" : fmt::format("{}{}", prefix, stage.reason);
  return stage.converged;
}

// Homothetic dilation of grains and cell about the origin (the fixed walls), so that the solid
// fraction drops by the relative amount `dilation`.
template <int D>
void dilate(state::System<D>& s, double dilation) {
  const double factor = std::pow(1.0 / (1.0 - dilation), 1.0 / D);
  auto& p = s.particles;
  for (int a = 0; a < D; ++a)
    for (double& x : p.x[a]) x *= factor;
  s.cell.h *= factor;
  s.cell.h_dot.setZero();
}

// Random grain velocities of the given rms speed (zero total momentum in a periodic cell), drawn as
// for the gas (unit_random): the same on every library.
template <int D>
void agitate(state::System<D>& s, double speed, std::uint64_t seed) {
  auto& p = s.particles;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  auto unit = [&] { return 2.0 * unit_random(rng) - 1.0; };
  Vec<D> momentum = Vec<D>::Zero();
  double mass = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g) {
    Vec<D> v;
    for (int a = 0; a < D; ++a) v[a] = unit();
    p.set_velocity(g, v);
    momentum += p.mass[g] * v;
    mass += p.mass[g];
  }
  const Vec<D> drift = s.cell.all_walled() ? Vec<D>::Zero() : Vec<D>(momentum / mass);
  double sum = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g) {
    p.set_velocity(g, p.velocity(g) - drift);
    sum += p.velocity(g).squaredNorm();
  }
  const double scale = sum > 0.0 ? speed / std::sqrt(sum / static_cast<double>(p.size())) : 0.0;
  for (std::size_t g = 0; g < p.size(); ++g) p.set_velocity(g, scale * p.velocity(g));
}

// Free flight at constant volume with elastic, frictionless collisions (no energy lost, so the
// grains keep rearranging for the whole duration).
template <int D>
void agitation_stage(state::System<D>& s, const ProtocolDef& def, const dynamics::StageObserver<D>& observer) {
  dynamics::EquilibriumCriterion criterion = def.compression.equilibrium;
  criterion.reference_pressure = def.low_pressure;
  const double damping = s.contact.damping_ratio;
  s.contact.damping_ratio = 0.0;
  s.contact.friction_coefficient = 0.0;
  for (int a = 0; a < D; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::strain_rate;
    s.cell.driver[a].strain_rate = 0.0;
  }
  dynamics::prepare(s);
  const double kinetic_before = dynamics::grain_kinetic_energy(s);
  agitate(s, def.agitation_speed, def.seed);
  s.energy.relaxation_dissipation -= dynamics::grain_kinetic_energy(s) - kinetic_before;  // injected
  const auto steps = static_cast<long long>(std::ceil(def.agitation_duration / s.time_step));
  for (long long k = 1; k <= steps; ++k) {
    dynamics::step(s);
    if (observer && (k % def.compression.check_interval == 0 || k == steps))
      observer(s, "agitation", dynamics::check_equilibrium(s, criterion));
  }
  s.contact.damping_ratio = damping;
}

}  // namespace

template <int D>
ProtocolOutcome change_pressure(state::System<D>& s, double from_pressure, const ProtocolDef& def,
                                const dynamics::StageObserver<D>& observer, std::string_view prefix) {
  ProtocolOutcome out;
  if (!(from_pressure > 0.0) || !(def.pressure > 0.0) || !(def.pressure_ratio > 1.0))
    throw std::invalid_argument("change_pressure: pressures must be > 0 and the ratio > 1");
  const double span = std::log(def.pressure / from_pressure);
  const int stages = std::max(1, static_cast<int>(std::ceil(std::abs(span) / std::log(def.pressure_ratio) - 1e-9)));
  for (int k = 1; k <= stages; ++k) {
    const double target = k == stages ? def.pressure : from_pressure * std::exp(span * k / stages);
    const std::string name = fmt::format("{}pressure_{}_of_{}:", prefix, k, stages);
    if (!compress_stage(s, def, target, true, name, observer, out)) return out;
  }
  return out;
}

template <int D>
ProtocolOutcome run_protocol(state::System<D>& s, const ProtocolDef& def, const dynamics::StageObserver<D>& observer) {
  ProtocolOutcome out;
  const double low = std::min(def.low_pressure > 0.0 ? def.low_pressure : def.pressure, def.pressure);
  switch (def.state) {
    case SampleState::frictionless:
      dynamics::set_friction_unloaded(s, 0.0);
      if (!compress_stage(s, def, def.pressure, false, "", observer, out)) return out;
      break;
    case SampleState::A: {
      // The frictionless packing is relaxed only to the tolerance of the jammed state (see
      // kJammedStateTolerance); the frictional stage, even at low == P, brings it to the test's.
      ProtocolDef jamming = def;
      jamming.compression.equilibrium.tolerance = std::max(
          def.compression.equilibrium.tolerance, def.frictionless_tolerance > 0.0 ? def.frictionless_tolerance : kJammedStateTolerance);
      dynamics::set_friction_unloaded(s, 0.0);
      if (!compress_stage(s, jamming, low, false, "frictionless:", observer, out)) return out;
      dynamics::set_friction_unloaded(s, def.friction);
      if (low < def.pressure || jamming.compression.equilibrium.tolerance > def.compression.equilibrium.tolerance)
        out = change_pressure(s, low, def, observer, "frictional:");
      break;
    }
    case SampleState::C: {
      // The frictionless packing is about to be dilated and agitated: any dense one will do, so it
      // need not be relaxed as finely as the final state.
      ProtocolDef dense = def;
      dense.compression.equilibrium.tolerance = std::max(
          def.compression.equilibrium.tolerance, def.frictionless_tolerance > 0.0 ? def.frictionless_tolerance : kDenseStateTolerance);
      dynamics::set_friction_unloaded(s, 0.0);
      if (!compress_stage(s, dense, low, false, "frictionless:", observer, out)) return out;
      dilate(s, def.dilation);
      ProtocolDef agitation = def;
      agitation.low_pressure = low;
      agitation_stage(s, agitation, observer);
      dynamics::set_friction_unloaded(s, def.friction);
      if (!compress_stage(s, def, def.pressure, false, "frictional:", observer, out)) return out;
      break;
    }
    case SampleState::D:
      dynamics::set_friction_unloaded(s, def.friction);
      if (!compress_stage(s, def, def.pressure, false, "frictional:", observer, out)) return out;
      break;
  }
  // The saved sample has the test friction; for the frictionless route, with every spring unloaded.
  if (def.state == SampleState::frictionless) dynamics::set_friction_unloaded(s, def.friction);
  dynamics::EquilibriumCriterion criterion = def.compression.equilibrium;
  criterion.reference_pressure = def.pressure;
  out.last = dynamics::check_equilibrium(s, criterion);
  if (out.converged && !out.last.satisfied) {
    out.converged = false;
    out.reason = "equilibrium lost when friction was set";
  }
  return out;
}

template ProtocolOutcome run_protocol(state::System<2>&, const ProtocolDef&, const dynamics::StageObserver<2>&);
template ProtocolOutcome run_protocol(state::System<3>&, const ProtocolDef&, const dynamics::StageObserver<3>&);
template ProtocolOutcome change_pressure(state::System<2>&, double, const ProtocolDef&,
                                         const dynamics::StageObserver<2>&, std::string_view);
template ProtocolOutcome change_pressure(state::System<3>&, double, const ProtocolDef&,
                                         const dynamics::StageObserver<3>&, std::string_view);

}  // namespace staircase::prep
