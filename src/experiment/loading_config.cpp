#include "staircase/experiment/loading_config.hpp"

#include <cmath>

#include "staircase/experiment/system_builder.hpp"

namespace staircase::experiment {
namespace {

// sqrt(P / m) in 2D, sqrt(a P / m) in 3D: the strain rate of inertial number 1.
template <int D>
double unit_inertial_rate(const state::System<D>& s, double pressure) {
  const double m = experiment::mean_grain_mass(s), a = experiment::largest_diameter(s);
  return D == 2 ? std::sqrt(pressure / m) : std::sqrt(a * pressure / m);
}

}  // namespace

loading::SicDef sic_definition(const io::Config& c, const dynamics::EquilibriumCriterion& criterion,
                               const std::vector<double>& unload_at) {
  const double pressure = c.real("sample.pressure");
  loading::SicDef def;
  def.pressure = pressure;
  def.dq = c.real("test.dq_over_p") * pressure;
  def.max_q = c.real("test.max_q_over_p") * pressure;
  def.start_q = c.real("test.start_q_over_p") * pressure;
  def.max_axial_strain = c.real("test.sic_max_axial_strain");
  for (double u : unload_at) def.unload_at.push_back(u * pressure);
  def.unload_by = c.real("test.unload_by") * pressure;
  def.relaxation.method = c.text("test.relaxation") == "fire" ? dynamics::Relaxation::fire : dynamics::Relaxation::dynamics;
  def.relaxation.fire.max_time_step_factor = c.real("test.fire_time_step_factor");
  def.relaxation.criterion = criterion;
  def.relaxation.max_steps = c.integer("test.max_steps");
  def.relaxation.check_interval = c.integer("test.check_interval");
  return def;
}

template <int D>
double src_strain_rate(const io::Config& c, const state::System<D>& s) {
  const double rate = c.real("test.strain_rate");
  return rate != 0.0 ? rate : c.real("test.inertial_number") * unit_inertial_rate(s, c.real("sample.pressure"));
}

template <int D>
double inertial_number_of(const state::System<D>& s, double strain_rate, double pressure) {
  return strain_rate / unit_inertial_rate(s, pressure);
}

template <int D>
loading::SrcDef src_definition(const io::Config& c, const state::System<D>& s, const dynamics::EquilibriumCriterion& criterion,
                               const std::vector<double>& unload_at) {
  loading::SrcDef def;
  def.pressure = c.real("sample.pressure");
  def.strain_rate = src_strain_rate(c, s);
  def.max_axial_strain = c.real("test.max_axial_strain");
  def.record_interval = c.real("test.record_interval");
  def.unload_at = unload_at;
  def.unload_by = c.real("test.unload_by");
  def.criterion = criterion;
  return def;
}

template double src_strain_rate<2>(const io::Config&, const state::System<2>&);
template double src_strain_rate<3>(const io::Config&, const state::System<3>&);
template double inertial_number_of<2>(const state::System<2>&, double, double);
template double inertial_number_of<3>(const state::System<3>&, double, double);
template loading::SrcDef src_definition<2>(const io::Config&, const state::System<2>&, const dynamics::EquilibriumCriterion&,
                                           const std::vector<double>&);
template loading::SrcDef src_definition<3>(const io::Config&, const state::System<3>&, const dynamics::EquilibriumCriterion&,
                                           const std::vector<double>&);

}  // namespace staircase::experiment
