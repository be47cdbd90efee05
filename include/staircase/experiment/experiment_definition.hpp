#pragma once
// An experiment's configuration read once into what its runner uses (run_experiment.cpp): the test
// kind, the pressure and the equilibrium criterion, the outputs, and the keys of the dynamic tests
// that their own definitions (loading_config.hpp, protocol_config.hpp, run_static.hpp) do not hold.
#include <string>
#include <vector>

#include "staircase/dynamics/equilibrium.hpp"
#include "staircase/experiment/test_kind.hpp"
#include "staircase/io/config.hpp"

namespace staircase::experiment {

struct OutputDef {
  std::string progress;               // output.progress: the progress line on stderr
  bool indeterminacy = false;         // output.indeterminacy: the state columns and keys of theory 13
  bool save_sample = true;            // output.save_sample: prepared.sample and final.sample
  bool lammps_data = false;           // output.lammps_data: final.data
  bool vtk = false;                   // output.vtk: snapshots in vtk/
  long long vtk_interval = 0;         // output.vtk_interval: steps between snapshots (0: first and last)
  long long checkpoint_interval = 0;  // output.checkpoint_interval: steps between checkpoints (0: none)
};

struct ExperimentDef {
  TestKind kind = TestKind::measure;
  double pressure = 0.0;                     // sample.pressure: P, the unit of loads and stresses
  dynamics::EquilibriumCriterion criterion;  // test.tolerance, at P
  bool prepare_first = false;                // no sample.from: the test prepares a generated gas first
  std::vector<double> unload_at;             // test.unload_at, over P or as axial strains (unload_points.hpp)
  OutputDef output;
  // biaxial_sic and triaxial_src
  double test_damping = 0.0;                 // test.damping: the normal damping during the test
  bool ncc = false;                          // test.ncc: no contact creation
  double stair_ratio = 0.0;                  // test.stair_ratio (biaxial_sic: first_stair_q_over_p)
  double burst_ratio = 0.0;                  // test.burst_ratio (biaxial_sic: first_burst_q_over_p)
  double boundary_mass_factor = 0.0;         // test.boundary_mass_factor (triaxial_src)
  double boundary_damping_ratio = 0.0;       // test.boundary_damping_ratio (triaxial_src)
  double sic_boundary_damping_ratio = 0.0;   // test.sic_boundary_damping_ratio (biaxial_sic)
  // run
  long long steps = 0;                       // test.steps
  long long check_interval = 0;              // test.check_interval
};

// Throws core::InputError on a bad test.kind or test.unload_at (the messages of test_kind() and
// unload_points()).
ExperimentDef experiment_definition(const io::Config& config);

}  // namespace staircase::experiment
