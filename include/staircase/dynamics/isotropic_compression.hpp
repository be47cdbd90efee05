#pragma once
// Isotropic compression to a target pressure, the loading program that turns a gas into a packing
// (SPEC 5). Stage 1 shrinks every axis at a constant strain rate until the mean stress on the
// axes has stayed above the target for a whole check interval with at least d contacts per grain
// (a jammed packing, not a gas); stage 2 drives every axis towards the target stress (walls or cell with
// their own mass and damping) until the equilibrium criterion holds or the step budget is spent.
// Friction during compression is test.compress_friction (0: frictionless, as in SPEC 5); the test
// value is set afterwards with all tangential forces zero.
#include <functional>
#include <string>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/system.hpp"

namespace staircase::dynamics {

struct CompressionDef {
  double pressure = 0.0;             // target P, compression positive
  double strain_rate = 0.0;          // of stage 1 [1/time]
  double friction_during = 0.0;      // mu while compressing
  double friction_after = 0.0;       // mu of the test that follows
  EquilibriumCriterion equilibrium;  // with reference_pressure = pressure
  long long max_steps = 0;
  long long check_interval = 200;
};

enum class CompressionStage { strain_driven, stress_driven, done };

struct CompressionOutcome {
  bool converged = false;
  std::string reason;  // "equilibrium" or why it stopped
  EquilibriumReport last;
};

// Called every check_interval steps (and at the end) with the stage and the last equilibrium check.
template <int D>
using CompressionObserver = std::function<void(System<D>&, CompressionStage, const EquilibriumReport&)>;

template <int D>
CompressionOutcome compress_isotropically(System<D>& system, const CompressionDef& def,
                                          const CompressionObserver<D>& observer = {});

}  // namespace staircase::dynamics
