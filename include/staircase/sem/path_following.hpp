#pragma once
// The loading path of a 2D walled sample by the static elastoplastic method (theory 10.3): the
// lateral stress held at P, the deviator q raised (or lowered) through a continuous sequence of
// equilibrium states of the contact network, without dynamics. Between two events the response is
// linear, dU = K(status)^-1 b dq, so the path is followed from event to event: a sticking contact
// reaching the Coulomb cone, a sliding contact sticking again (found by the status iteration), a
// contact opening, an open contact closing again. Statuses are made consistent with each increment
// (guess, solve, check, flip; a contact at the apex of its cone gets the one status its response
// allows, a grain is never left with every contact sliding under the non-associated rule, and a
// cycle of flips is settled by trying the combinations of the cycling contacts: docs/theory.md
// 10.3.1, 10.3.2); positions, normals, levers and forces are updated as the path goes,
// and the small out-of-balance forces that the finite steps leave are removed by Newton corrections
// with the same tangent matrix. Contacts are created only where a gap of the initial state closes
// (SemDef::gap_pairs; none at all is exact in the rigid limit), and where the network wedges a
// rattler, which then rejoins it (SemDef::wedged_rattlers).
//
// The path ends at q1, where no stable equilibrium is left on the network: the second-order work
// b . dU along the consistent response turns negative, the consistent system is singular, the
// response diverges (its axial compliance exceeds divergence_factor times the initial one), or no
// consistent set of statuses exists. The outcome says which.
#include <functional>
#include <string>
#include <vector>

#include "staircase/sem/energy_ledger.hpp"
#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase::sem {

struct SemDef {
  double pressure = 0.0;           // lateral stress P, and the axial stress at q = 0
  double max_q = 0.0;              // the path ends there if q1 is not reached before
  double record_dq = 0.0;          // a state is recorded at every multiple of it (and at the end)
  std::vector<double> unload_at;   // values of q where the load is reversed
  double unload_by = 0.0;          // by how much q is lowered on each unloading branch
  StiffnessParts parts;
  double tolerance = 1e-5;         // out-of-balance force allowed, in units of P a (grains) and P L (walls)
  double divergence_factor = 1e4;  // q1 when the axial compliance exceeds this many times the initial one
  long long max_events = 10000000;
  double gap_pairs = 0.0;          // contact creation: pairs of network grains (and grain-wall pairs) with a gap
                                   // below this many largest diameters join the network open, and close when
                                   // their gap does (non-associated rule; 0: no contact is created)
  bool wedged_rattlers = false;    // with gap_pairs: grains outside the network (rattlers, departed grains) keep
                                   // DOFs and their gap pairs, are pushed out of the network's way at every
                                   // step, and rejoin it when it wedges them (track_detached_grains)
  bool warm_lcp = true;            // status LCPs started from the iteration's statuses (lemke.hpp); false:
                                   // every one solved cold (the same solutions where both solve; a check)
  double max_step = 0.0;           // largest change of q in one linear step (0: none; steps cut finer
                                   // than the events, for the step-length dependence of the energy balance)
  bool equilibrium_correction = false; // every state of the path brought to equilibrium, to the rounding
                                       // floor (equilibrium_correction.hpp); false: the out-of-balance
                                       // forces a step leaves are corrected to 0.1 tolerance only (records:
                                       // 1e-3 tolerance), and the energy ledger books the step and its
                                       // corrections as separate moves
  double energy_step_budget = 0.0;     // with equilibrium_correction: the steps cut so that each leaves an
                                       // energy residual below this fraction of its work (ChordStepControl;
                                       // 0: event to event)
};

struct SemPoint {
  double q = 0.0;
  bool unloading = false;
  long long events = 0;             // events since the start of the path
  std::size_t sliding = 0;          // sliding contacts (frictional ones)
  std::size_t open = 0;             // contacts of the initial network now open
  double path_stiffness = 0.0;      // (dU . K dU) / |dU|^2 along the response, in units of the mean K_N
  double second_order_work = 0.0;   // dF_ext . dU over the last event-to-event segment [energy]
  double residual = 0.0;            // largest out-of-balance force after the corrections (units above)
  EnergyBalance energy;             // the energy ledger since the start of the path (energy_ledger.hpp)
};

struct SemOutcome {
  bool reached_max_q = false;
  double q1 = 0.0;                  // the last q of a stable equilibrium (max_q if reached)
  std::string reason;               // why the path ended
  bool events_spent = false;        // it stopped at max_events, before q1: an incomplete run
  long long events = 0;
  std::size_t sliding = 0;
  std::size_t open = 0;
  long long factorizations = 0;    // sparse LU factorizations of K
  long long refactorizations = 0;  // of which reused the pivots of the previous one (klu_refactor)
  long long reused_factorizations = 0;  // of which took back the factors of the one before (the same K0)
  long long low_rank_updates = 0;  // contact status changes applied as low-rank updates of K
  long long rebased_updates = 0;   // times the low-rank part was replaced by the net change against K0
  long long solves = 0;            // sparse solves with the factorized K (responses, corrections, updates)
  long long corrections = 0;       // of which Newton corrections of the out-of-balance forces
  long long status_iterations = 0; // solves of the consistency iteration (one per trial set of statuses)
  double factor_seconds = 0.0;     // wall time in the factorizations
  double solve_seconds = 0.0;      // wall time in the solves and the low-rank updates
  long long status_flips = 0;       // contacts whose status the consistency iteration changed
  long long status_enumerations = 0;  // cycles of the iteration resolved by trying every combination of the cycling contacts
  long long ambiguous_statuses = 0;   // of which more than one combination was consistent (a non-unique response)
  long long lcp_solves = 0;           // status problems solved as complementarity problems (Lemke's method)
  long long lcp_warm_solves = 0;      // of those, solved from the iteration's statuses (no cold path)
  long long weak_grains_released = 0;  // grains of nearly no force taken out of the network instead of ending the path
  long long probe_steps = 0;           // 3D: steps taken with the dynamics' statuses where the status LCP ended on a ray
  long long step_retries = 0;          // 3D: steps retried shorter (their corrections jumped, or their relaxation snapped)
  long long correction_lcps = 0;       // 3D: corrections whose slips the cone's complementarity problem decided
  long long relaxations = 0;           // 3D: equilibria found by the dynamics' relaxation where the corrections failed
  long long relaxation_steps = 0;      // 3D: the time steps of those relaxations
  std::vector<double> stiffness_history;  // path stiffness of the last segments before the end (oldest first)
  std::vector<double> q_history;          // the q of those segments
  EnergyBalance energy;                   // the energy ledger at the last equilibrium state
};

using SemObserver = std::function<void(state::System<2>&, const SemPoint&)>;

// From an equilibrium state of s (forces evaluated, at rest) with the walls stress-controlled;
// s is left in the last equilibrium state, its contact history written back.
SemOutcome follow_path(state::System<2>& s, const SemDef& def, const SemObserver& on_record);

}  // namespace staircase::sem
