#include "staircase/experiment/static_config.hpp"

namespace staircase::experiment {

sem::SemDef sem_definition(const io::Config& c, double pressure, const std::vector<double>& unload_at) {
  sem::SemDef def;
  def.pressure = pressure;
  def.max_q = c.real("test.max_q_over_p") * pressure;
  def.record_dq = c.real("test.dq_over_p") * pressure;
  for (double u : unload_at) def.unload_at.push_back(u * pressure);
  def.unload_by = c.real("test.unload_by") * pressure;
  def.parts.spring = c.boolean("test.stiffness_spring");
  def.parts.geometric = c.boolean("test.stiffness_geometric");
  def.parts.load = c.boolean("test.stiffness_load");
  def.parts.sliding_rule = c.text("test.sliding_rule") == "associated" ? sem::SlidingRule::associated
                                                                       : sem::SlidingRule::non_associated;
  def.tolerance = c.real("test.tolerance");
  def.divergence_factor = c.real("test.sem_divergence");
  def.gap_pairs = c.real("test.sem_gap_pairs");
  def.wedged_rattlers = c.boolean("test.sem_wedged_rattlers");
  def.max_events = c.integer("test.max_events");
  def.equilibrium_correction = c.boolean("test.equilibrium_correction");
  def.energy_step_budget = c.real("test.energy_step_budget");
  return def;
}

YieldDef yield_definition(const io::Config& c, double pressure) {
  YieldDef def;
  def.limit.pressure = pressure;
  def.limit.pyramid_faces = static_cast<int>(c.integer("test.pyramid_faces"));
  def.limit.orthogonal_cell = c.boolean("test.orthogonal_cell");
  def.kinematic_check = c.boolean("test.limit_check");
  return def;
}

}  // namespace staircase::experiment
