#pragma once
// Strain-rate-controlled (SRC) test (SPEC 6): the axial axis (the last one) shortens at a constant
// rate, the lateral axes are held at the stress P by their own dynamics (walls or periodic cell, with
// their mass and damping). A row is recorded every `record_interval` of axial strain. Unloading: at
// each of the given axial strains the rate is reversed until the strain has decreased by a given
// amount, then loading resumes.
#include <functional>
#include <string>
#include <vector>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/dynamics/system.hpp"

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
using SrcObserver = std::function<void(dynamics::System<D>&, const SrcPoint&, const dynamics::EquilibriumReport&)>;

struct SrcOutcome {
  bool complete = false;
  std::string reason;
};

template <int D>
SrcOutcome run_src_test(dynamics::System<D>& system, const SrcDef& def, const SrcObserver<D>& on_record);

}  // namespace staircase::loading
