#include "staircase/experiment/state_summary.hpp"

#include <omp.h>

#include <Eigen/Eigenvalues>

#include "staircase/analysis/bulk_measures.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/experiment/system_builder.hpp"

namespace staircase::experiment {

template <int D>
nlohmann::json matrix_json(const Mat<D>& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) out.push_back(m(a, b));
  return out;
}

template <int D>
nlohmann::json vector_json(const Vec<D>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int a = 0; a < D; ++a) out.push_back(v[a]);
  return out;
}

template <int D>
nlohmann::json summary_of(state::System<D>& s, const analysis::StateMeasures<D>& m, const io::Config& c,
                          double pressure) {
  const double a = experiment::largest_diameter(s);
  nlohmann::json j;
  j["dim"] = D;
  j["n"] = s.particles.size();
  j["phi"] = m.solid_fraction;
  j["z"] = m.coordination.z;
  j["z_star"] = m.coordination.z_star;
  j["rattler_fraction"] = m.coordination.rattler_fraction;
  const auto bulk = analysis::bulk_measures(s, m.coordination, a);
  j["phi_bulk"] = bulk.solid_fraction;
  j["z_bulk"] = bulk.z;
  j["z_star_bulk"] = bulk.z_star;
  j["rattler_fraction_bulk"] = bulk.rattler_fraction;
  j["bulk_grains"] = bulk.grains;
  j["pressure"] = m.mean_stress;
  {
    // Deviation from isotropy: spread of the principal stresses over the mean (0 when isotropic).
    const Eigen::SelfAdjointEigenSolver<Mat<D>> principal(m.love_weber);
    const double p = m.love_weber.trace() / D;
    j["stress_anisotropy"] = p != 0.0 ? (principal.eigenvalues().maxCoeff() - principal.eigenvalues().minCoeff()) / p : 0.0;
  }
  j["reference_pressure"] = pressure;
  j["stress"] = matrix_json<D>(m.love_weber);
  j["axis_stress"] = vector_json<D>(m.axis_stress);
  if (s.cell.any_walls()) {
    nlohmann::json walls;
    for (int k = 0; k < D; ++k)
      if (s.cell.walled(k)) walls[std::string(1, "xyz"[k])] = m.axis_stress[k];
    j["wall_stress"] = walls;
  }
  j["q_over_p"] = m.deviator / pressure;
  j["strain"] = vector_json<D>(m.strain);
  j["eps_v"] = m.volumetric_strain;
  j["kappa"] = analysis::stiffness_number(s.contact, D, pressure, a);
  j["contact_law"] = std::holds_alternative<contact::LinearSpring>(s.contact.elastic) ? "linear" : "hertz_mindlin";
  j["friction"] = s.contact.friction_coefficient;
  j["grain_contacts"] = m.coordination.grain_contacts;
  j["wall_contacts"] = m.coordination.wall_contacts;
  j["sliding_fraction"] = m.coordination.sliding_fraction;
  j["kinetic_energy"] = m.kinetic_energy;
  j["elastic_energy"] = m.elastic_energy;
  j["energy"] = {{"boundary_work", s.energy.boundary_work},
                 {"damping_dissipation", s.energy.damping_dissipation},
                 {"friction_dissipation", s.energy.friction_dissipation},
                 {"boundary_dissipation", s.energy.boundary_dissipation},
                 {"relaxation_dissipation", s.energy.relaxation_dissipation},
                 {"boundary_kinetic", dynamics::boundary_kinetic_energy(s)}};
  j["max_force"] = m.equilibrium.max_force;
  j["max_torque"] = m.equilibrium.max_torque;
  j["stress_error"] = m.equilibrium.stress_error;
  j["in_equilibrium"] = m.equilibrium.satisfied;
  j["tolerance"] = c.real("test.tolerance");
  j["time_step"] = s.time_step;
  j["time"] = s.time;
  j["steps"] = s.steps;
  j["neighbor_builds"] = s.neighbors.builds();
  j["threads"] = omp_get_max_threads();
  return j;
}

template nlohmann::json matrix_json<2>(const Mat<2>&);
template nlohmann::json matrix_json<3>(const Mat<3>&);
template nlohmann::json vector_json<2>(const Vec<2>&);
template nlohmann::json vector_json<3>(const Vec<3>&);
template nlohmann::json summary_of(state::System<2>&, const analysis::StateMeasures<2>&, const io::Config&, double);
template nlohmann::json summary_of(state::System<3>&, const analysis::StateMeasures<3>&, const io::Config&, double);

}  // namespace staircase::experiment
