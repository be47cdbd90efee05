#pragma once
// Preparation protocols (theory 9.4): the routes from a granular gas to a packing in equilibrium under
// an isotropic pressure P, and the quasistatic change of a packing's pressure.
//
//  - frictionless (2D study): frictionless compression to P; then friction set to the test value
//    with every tangential spring unloaded;
//  - A: frictionless compression to a low pressure (close to random close packing), friction set
//    with unloaded springs, then quasistatic compression to P with friction;
//  - C: the dense frictionless packing of A at the low pressure, dilated homothetically (solid
//    fraction down by `dilation`), agitated at constant volume (random velocities, elastic and
//    frictionless collisions) and recompressed with friction to P: dense but poorly coordinated;
//  - D: compression of the gas with friction: loose and poorly coordinated.
// Each stage ends in equilibrium (or reports the stage whose budget ran out).
#include <cstdint>
#include <string>
#include <string_view>

#include "staircase/dynamics/isotropic_compression.hpp"

namespace staircase::prep {

enum class SampleState { frictionless, A, C, D };

// "frictionless", "A", "C", "D"; throws core::InputError otherwise.
SampleState parse_sample_state(std::string_view text);
std::string_view to_string(SampleState state);

struct ProtocolDef {
  SampleState state = SampleState::frictionless;
  double pressure = 0.0;       // target P
  double low_pressure = 0.0;   // A, C: the frictionless stage (<= pressure)
  double friction = 0.0;       // the friction of the frictional stages and of the saved sample
  // A, C: equilibrium tolerance of the frictionless stage (0: 3e-2 for A, 0.5 for C; never below
  // the test's); the final state always meets the test's tolerance.
  double frictionless_tolerance = 0.0;
  dynamics::CompressionDef compression;  // relaxation, tolerance, budget per stage (pressure set per stage)
  // How the stages with frictionless contacts hold the pressure (compression.pressure_control is
  // that of the frictional ones).
  dynamics::PressureControl frictionless_control = dynamics::PressureControl::boundaries;
  // The servo rate of each compression stage: compression.strain_rate when not 0, else
  // inertial_number * inertial_rate_scale * sqrt(P_stage) (scale sqrt(1/m) in 2D, sqrt(a/m) in 3D).
  double inertial_number = 0.0;
  double inertial_rate_scale = 0.0;
  double pressure_ratio = 2.0; // quasistatic pressure changes go by factors of at most this
  double dilation = 0.01;      // C: relative decrease of the solid fraction
  double agitation_speed = 0.0;     // C: rms speed of the random grain velocities
  double agitation_duration = 0.0;  // C: time of free flight at constant volume
  std::uint64_t seed = 1;      // C: the random velocities
};

struct ProtocolOutcome {
  bool converged = false;
  std::string reason;
  dynamics::EquilibriumReport last;
};

template <int D>
ProtocolOutcome run_protocol(state::System<D>& system, const ProtocolDef& def,
                             const dynamics::StageObserver<D>& observer = {});

// Brings a packing in equilibrium at `from_pressure` to `def.pressure`, quasistatically: the
// target changes geometrically by factors of at most def.pressure_ratio, each intermediate state
// relaxed to equilibrium under stress control with the friction and springs the sample has.
template <int D>
ProtocolOutcome change_pressure(state::System<D>& system, double from_pressure, const ProtocolDef& def,
                                const dynamics::StageObserver<D>& observer = {}, std::string_view stage_prefix = "");

}  // namespace staircase::prep
