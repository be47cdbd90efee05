#pragma once
// Stress-increment-controlled (SIC) test (theory 9.8): the lateral axes held at the stress P, the axial
// axis (the last one) at P + q with q raised by steps dq; after each step the packing relaxes until
// the equilibrium criterion holds, and that equilibrium state is a point of the curve. A step that
// cannot reach equilibrium within its budget ends the test (this is how the peak is found, and the
// rearrangements of the "staircase" show as steps that need many time steps and a burst of kinetic
// energy). Unloading: at each of the given values of q the load is reversed, lowered by a given
// amount in steps dq, then raised again.
#include <functional>
#include <string>
#include <vector>

#include "staircase/dynamics/relaxation.hpp"
#include "staircase/state/system.hpp"

namespace staircase::loading {

struct SicDef {
  double pressure = 0.0;               // lateral stress P
  double dq = 0.0;                     // load increment (> 0)
  double max_q = 0.0;                  // the test ends when q reaches it
  double start_q = 0.0;                // the deviator the system carries at the start: q = start_q + k dq
  double max_axial_strain = 0.0;       // > 0: it also ends (complete) at the first equilibrium state
                                       // whose axial strain reaches this
  std::vector<double> unload_at;       // values of q, ascending, where the load is reversed
  double unload_by = 0.0;              // the decrease of q of each unloading branch
  dynamics::RelaxationDef relaxation;  // per increment; criterion reference = P
};

struct SicPoint {
  int increment = 0;                   // 0: the initial state
  double q = 0.0;                      // the deviator applied
  bool unloading = false;              // on an unloading branch
  long long relaxation_steps = 0;      // time steps this increment took
  double peak_kinetic_energy = 0.0;    // the largest grain kinetic energy during it
};

struct SicOutcome {
  bool complete = false;  // reached max_q, or max_axial_strain
  std::string reason;
  int increments = 0;
  double last_equilibrium_q = 0.0;
  // The increment that did not reach equilibrium within its step budget, where the test ended on
  // one: its load, whether it unloads, and the axial strain when the budget ran out (the system is
  // left in that state). Its strain so far is a lower bound of the step it was taking.
  bool stalled = false;
  double stalled_q = 0.0;
  bool stalled_unloading = false;
  double stalled_axial_strain = 0.0;
};

template <int D>
using SicObserver = std::function<void(state::System<D>&, const SicPoint&, const dynamics::EquilibriumReport&)>;

// Where the test stands at the end of an increment (after on_equilibrium): with the system at that
// equilibrium state, all a checkpoint needs to continue the test exactly (FIRE and the relaxation
// keep no state from one increment to the next).
struct SicProgress {
  int increment = 0;  // increments done (0: the initial state)
};

// Called at the end of every increment, the initial state included, after on_equilibrium; a
// checkpoint written there (io::checkpoint) and resumed continues the test bit for bit.
template <int D>
using SicCheckpointHook = std::function<void(state::System<D>&, const SicProgress&)>;

// on_equilibrium: each equilibrium state (the initial one included); on_check: every check interval.
// resume_from: continue a test from a checkpoint taken at that point (the system loaded and made
// ready by io::resume, not prepared again): the initial state is neither prepared nor recorded.
template <int D>
SicOutcome run_sic_test(state::System<D>& system, const SicDef& def, const SicObserver<D>& on_equilibrium,
                        const dynamics::CheckObserver<D>& on_check = {},
                        const SicCheckpointHook<D>& at_increment_end = {}, const SicProgress* resume_from = nullptr);

// The applied q of every increment, loading and unloading branches included (the program only).
std::vector<std::pair<double, bool>> sic_load_program(const SicDef& def);

}  // namespace staircase::loading
