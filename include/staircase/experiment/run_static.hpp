#pragma once
// The static experiments, which compute equilibrium states from the stiffness matrix of the contact
// network instead of integrating the dynamics: test.kind = "sem" (the 2D biaxial loading path to
// q1, theory 10.3) and "moduli" (elastic moduli by static condensation, theory 10.4). Same outputs as the
// other kinds: summary.json, curve.csv (sem), final.sample.
#include <filesystem>

#include "staircase/io/config.hpp"

namespace staircase::experiment {

int run_static_experiment(const io::Config& config, const std::filesystem::path& out_dir);

}  // namespace staircase::experiment
