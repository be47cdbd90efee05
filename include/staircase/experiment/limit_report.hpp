#pragma once
// The outputs of test.kind = "yield" (limit analysis, SPEC 8): the summary.json entries and the
// per-contact file limit_forces.csv of the LP optimum.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "staircase/sem/limit_analysis.hpp"

namespace staircase::experiment {

// qu_over_p, limit_status, limit_sliding_contacts, ... (docs/formats.md, "summary.json").
template <int D>
nlohmann::json limit_summary(const sem::LimitResult<D>& result, double pressure);

// One row per contact of the network: i, j (-1 for a wall), wall (-1 for a grain pair, else 2 k for
// the fixed and 2 k + 1 for the mobile wall of axis k), f_n, f_t (2D: signed along t; 3D: |F_T|),
// at_limit (1 on the Coulomb cone or the pyramid's boundary). Written atomically.
template <int D>
void write_limit_forces(const std::filesystem::path& path, const sem::LimitResult<D>& result);

}  // namespace staircase::experiment
