#include "staircase/experiment/experiment_definition.hpp"

#include "staircase/experiment/unload_points.hpp"

namespace staircase::experiment {

ExperimentDef experiment_definition(const io::Config& c) {
  ExperimentDef def;
  def.kind = test_kind(c);
  def.pressure = c.real("sample.pressure");
  def.criterion.tolerance = c.real("test.tolerance");
  def.criterion.reference_pressure = def.pressure;
  def.prepare_first = c.text("sample.from").empty();
  def.unload_at = unload_points(c);
  def.output.progress = c.text("output.progress");
  def.output.indeterminacy = c.boolean("output.indeterminacy");
  def.output.save_sample = c.boolean("output.save_sample");
  def.output.lammps_data = c.boolean("output.lammps_data");
  def.output.vtk = c.boolean("output.vtk");
  def.output.vtk_interval = c.integer("output.vtk_interval");
  def.output.checkpoint_interval = c.integer("output.checkpoint_interval");
  def.test_damping = c.real("test.damping");
  def.ncc = c.boolean("test.ncc");
  def.stair_ratio = c.real("test.stair_ratio");
  def.burst_ratio = c.real("test.burst_ratio");
  def.boundary_mass_factor = c.real("test.boundary_mass_factor");
  def.boundary_damping_ratio = c.real("test.boundary_damping_ratio");
  def.sic_boundary_damping_ratio = c.real("test.sic_boundary_damping_ratio");
  def.steps = c.integer("test.steps");
  def.check_interval = c.integer("test.check_interval");
  return def;
}

}  // namespace staircase::experiment
