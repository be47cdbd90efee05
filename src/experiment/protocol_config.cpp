#include "staircase/experiment/protocol_config.hpp"

#include <cmath>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"
#include "staircase/experiment/system_builder.hpp"

namespace staircase::experiment {

template <int D>
prep::ProtocolDef protocol_from(const io::Config& c, const state::System<D>& s) {
  prep::ProtocolDef def;
  def.state = prep::parse_sample_state(c.text("sample.state"));
  def.pressure = c.real("sample.pressure");
  def.low_pressure = c.real("sample.low_pressure");
  if (def.low_pressure > def.pressure)
    throw core::InputError(fmt::format("sample.low_pressure = {} must not exceed sample.pressure = {}", def.low_pressure, def.pressure));
  const double low = def.low_pressure > 0.0 ? def.low_pressure : def.pressure;
  def.frictionless_tolerance = c.real("sample.frictionless_tolerance");
  def.friction = s.contact.friction_coefficient;
  def.pressure_ratio = c.real("test.pressure_ratio");
  if (!(def.pressure_ratio > 1.0))
    throw core::InputError(fmt::format("test.pressure_ratio = {} must be greater than 1", def.pressure_ratio));
  def.dilation = c.real("sample.dilation");
  if (!(def.dilation < 0.5)) throw core::InputError(fmt::format("sample.dilation = {} must be below 0.5", def.dilation));
  const double m = experiment::mean_grain_mass(s);
  const double a = experiment::largest_diameter(s);
  const double density = s.particles.mass[0] / geometry::Particles<D>::grain_volume(s.particles.radius[0]);
  def.agitation_speed = c.real("sample.agitation_speed") * std::sqrt(low / density);
  def.agitation_duration = c.real("sample.agitation_time") * a / def.agitation_speed;
  def.seed = static_cast<std::uint64_t>(c.integer("sample.seed"));

  auto& comp = def.compression;
  comp.strain_rate = 0.0;  // from the inertial number at each stage's pressure
  def.inertial_number = c.real("sample.compression_inertial_number");
  def.inertial_rate_scale = D == 2 ? std::sqrt(1.0 / m) : std::sqrt(a / m);
  comp.relaxation = c.text("test.relaxation") == "fire" ? dynamics::Relaxation::fire : dynamics::Relaxation::dynamics;
  comp.fire.max_time_step_factor = c.real("test.fire_time_step_factor");
  if (!(comp.fire.max_time_step_factor >= 1.0))
    throw core::InputError(fmt::format("test.fire_time_step_factor = {} must be at least 1", comp.fire.max_time_step_factor));
  def.frictionless_control = c.text("sample.pressure_control") == "cell_steps" ? dynamics::PressureControl::cell_steps
                                                                               : dynamics::PressureControl::boundaries;
  comp.equilibrium.tolerance = c.real("test.tolerance");
  const long long preparation_budget = c.integer("sample.preparation_max_steps");
  comp.max_steps = preparation_budget > 0 ? preparation_budget : c.integer("test.max_steps");
  comp.check_interval = c.integer("test.check_interval");
  return def;
}

template prep::ProtocolDef protocol_from(const io::Config&, const state::System<2>&);
template prep::ProtocolDef protocol_from(const io::Config&, const state::System<3>&);

}  // namespace staircase::experiment
