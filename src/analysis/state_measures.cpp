#include "staircase/analysis/state_measures.hpp"

#include <cmath>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

namespace staircase::analysis {

template <int D>
StateMeasures<D> measure_state(state::System<D>& s, const dynamics::EquilibriumCriterion& criterion) {
  StateMeasures<D> m;
  m.solid_fraction = solid_fraction(s);
  m.coordination = coordination(s);
  m.love_weber = dynamics::love_weber_stress(s);
  m.axis_stress = dynamics::axis_stress(s);
  m.strain = s.cell.strain();
  m.volumetric_strain = m.strain.sum();
  m.mean_stress = m.axis_stress.mean();
  double lateral = 0.0;
  for (int k = 0; k < D - 1; ++k) lateral += m.axis_stress[k] / (D - 1);
  m.deviator = m.axis_stress[D - 1] - lateral;
  m.kinetic_energy = dynamics::grain_kinetic_energy(s);
  m.elastic_energy = dynamics::elastic_energy(s);
  m.equilibrium = dynamics::check_equilibrium(s, criterion);
  return m;
}

double stiffness_number(const contact::ContactModel& model, int dim, double pressure, double diameter) {
  return std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (std::is_same_v<Law, contact::LinearSpring>) {
          return dim == 2 ? law.normal_stiffness / pressure : law.normal_stiffness / (pressure * diameter);
        } else {
          const double e_tilde = law.young_modulus / (1.0 - law.poisson_ratio * law.poisson_ratio);
          return std::pow(e_tilde / pressure, 2.0 / 3.0);
        }
      },
      model.elastic);
}

template StateMeasures<2> measure_state(state::System<2>&, const dynamics::EquilibriumCriterion&);
template StateMeasures<3> measure_state(state::System<3>&, const dynamics::EquilibriumCriterion&);

}  // namespace staircase::analysis
