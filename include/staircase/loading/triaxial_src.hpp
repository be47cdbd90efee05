#pragma once
// Strain-rate-controlled (SRC) test (theory 9.8): the axial axis (the last one) shortens at a constant
// rate, the lateral axes are held at the stress P by their own dynamics (walls or periodic cell, with
// their mass and damping). A row is recorded every `record_interval` of axial strain. Unloading: at
// each of the given axial strains the rate is reversed until the strain has decreased by a given
// amount, then loading resumes.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/state/system.hpp"

namespace staircase::loading {

struct SrcDef {
  double pressure = 0.0;          // lateral stress P
  double strain_rate = 0.0;       // axial shortening rate (> 0)
  double max_axial_strain = 0.0;  // the test ends there
  double record_interval = 0.0;   // axial strain between rows
  std::vector<double> unload_at;  // axial strains, ascending, where the rate is reversed
  double unload_by = 0.0;         // the strain decrease of each unloading branch
  dynamics::EquilibriumCriterion criterion;  // for the report of each row (reference = P)
};

struct SrcPoint {
  double axial_strain = 0.0;
  bool unloading = false;
  double peak_kinetic_energy = 0.0;  // since the previous row
  long long steps = 0;               // since the previous row
};

template <int D>
using SrcObserver = std::function<void(state::System<D>&, const SrcPoint&, const dynamics::EquilibriumReport&)>;

struct SrcOutcome {
  bool complete = false;
  std::string reason;
};

// Where the test stands just after a row (and after the reversal of the rate if the row was a
// turning point): with the system, all a checkpoint needs to continue the test exactly (the peak
// kinetic energy and the step count of the next row start from zero there).
struct SrcProgress {
  double last_recorded = 0.0;   // axial strain of the last row
  std::size_t next_unload = 0;  // index in unload_at of the next reversal
  bool unloading = false;
  double reverse_at = 0.0;      // while unloading: the strain where loading resumes
};

// Called after every row but the last, the initial one included; a checkpoint written there
// (io::checkpoint) and resumed continues the test bit for bit.
template <int D>
using SrcCheckpointHook = std::function<void(state::System<D>&, const SrcProgress&)>;

// resume_from: continue a test from a checkpoint taken at that point (the system loaded and made
// ready by io::resume, not prepared again): the initial state is not recorded.
template <int D>
SrcOutcome run_src_test(state::System<D>& system, const SrcDef& def, const SrcObserver<D>& on_record,
                        const SrcCheckpointHook<D>& after_record = {}, const SrcProgress* resume_from = nullptr);

}  // namespace staircase::loading
