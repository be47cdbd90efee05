#pragma once
// The static tests, which compute equilibrium states from the stiffness matrix of the contact
// network instead of integrating the dynamics: test.kind = "sem" (the 2D biaxial loading path to
// q1, theory 10.3), "moduli" (elastic moduli by static condensation, theory 10.4) and "yield" (the
// limit load by linear programming, theory 12). run_experiment runs them on the prepared or loaded
// sample, like the dynamic tests; their results go to summary.json (and curve.csv for sem).
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "staircase/experiment/experiment_definition.hpp"
#include "staircase/experiment/progress_line.hpp"
#include "staircase/experiment/test_kind.hpp"
#include "staircase/io/config.hpp"
#include "staircase/state/system.hpp"

namespace staircase::experiment {

// How a static test ended.
struct StaticEnd {
  bool complete = true;
  std::string reason;
};

// The rules of kinds, dimensions and boundaries of the static tests: core::InputError when the
// sample does not suit the test.
template <int D>
void check_static_start(const io::Config& config, TestKind kind, const state::System<D>& system);

// One static test (is_static_test(experiment.kind)) on a state at rest, its definition read from
// config (static_config.hpp); its summary keys go to extra.
template <int D>
StaticEnd run_static_test(const ExperimentDef& experiment, const io::Config& config, state::System<D>& system,
                          ProgressLine& progress, const std::filesystem::path& out_dir, nlohmann::json& extra);

}  // namespace staircase::experiment
