#include "staircase/loading/triaxial_src.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/relaxation.hpp"

namespace staircase::loading {
template <int D>
SrcOutcome run_src_test(state::System<D>& s, const SrcDef& def, const SrcObserver<D>& on_record,
                        const SrcCheckpointHook<D>& after_record, const SrcProgress* resume_from) {
  if (!(def.strain_rate > 0.0) || !(def.max_axial_strain > 0.0) || !(def.record_interval > 0.0))
    throw std::invalid_argument("SRC: strain rate, maximum strain and record interval must be > 0");
  SrcOutcome out;
  for (int a = 0; a < D - 1; ++a) {
    s.cell.driver[a].control = geometry::AxisControl::stress;
    s.cell.driver[a].target_stress = def.pressure;
  }
  auto& axial = s.cell.driver[D - 1];
  axial.control = geometry::AxisControl::strain_rate;
  axial.strain_rate = def.strain_rate;
  dynamics::EquilibriumCriterion criterion = def.criterion;
  criterion.reference_pressure = def.pressure;
  SrcPoint point;
  auto strain = [&] { return s.cell.strain()[D - 1]; };
  std::size_t next_unload = 0;
  double reverse_at = 0.0;  // while unloading: the strain where loading resumes
  bool unloading = false;
  double last_recorded = 0.0;
  long long steps_since = 0;
  const auto progress = [&] { return SrcProgress{last_recorded, next_unload, unloading, reverse_at}; };
  if (resume_from) {
    last_recorded = resume_from->last_recorded;
    next_unload = resume_from->next_unload;
    unloading = resume_from->unloading;
    reverse_at = resume_from->reverse_at;
    axial.strain_rate = unloading ? -def.strain_rate : def.strain_rate;
  } else {
    dynamics::prepare(s);
    on_record(s, point, dynamics::check_equilibrium(s, criterion));
    if (after_record) after_record(s, progress());
  }
  while (true) {
    dynamics::step(s);
    ++steps_since;
    if (steps_since % dynamics::kKineticSamplingSteps == 0)
      point.peak_kinetic_energy = std::max(point.peak_kinetic_energy, dynamics::grain_kinetic_energy(s));
    const double e = strain();
    const bool crossed = unloading ? e <= last_recorded - def.record_interval : e >= last_recorded + def.record_interval;
    bool turn = false;
    if (!unloading && next_unload < def.unload_at.size() && e >= def.unload_at[next_unload]) {
      turn = true;
      reverse_at = def.unload_at[next_unload] - def.unload_by;
      ++next_unload;
    } else if (unloading && e <= reverse_at) {
      turn = true;
    }
    const bool done = !unloading && e >= def.max_axial_strain;
    if (crossed || turn || done) {
      last_recorded = e;
      point.axial_strain = e;
      point.unloading = unloading;
      point.steps = steps_since;
      on_record(s, point, dynamics::check_equilibrium(s, criterion));
      point.peak_kinetic_energy = 0.0;
      steps_since = 0;
    }
    if (done) break;
    if (turn) {
      unloading = !unloading;
      axial.strain_rate = unloading ? -def.strain_rate : def.strain_rate;
    }
    if ((crossed || turn) && after_record) after_record(s, progress());
  }
  out.complete = true;
  out.reason = "max_axial_strain reached";
  return out;
}

template SrcOutcome run_src_test(state::System<2>&, const SrcDef&, const SrcObserver<2>&, const SrcCheckpointHook<2>&,
                                 const SrcProgress*);
template SrcOutcome run_src_test(state::System<3>&, const SrcDef&, const SrcObserver<3>&, const SrcCheckpointHook<3>&,
                                 const SrcProgress*);

}  // namespace staircase::loading
