#pragma once
// `staircase run`: one experiment from its configuration to its result folder. Builds the system
// first, so that bad input (core::InputError) leaves nothing behind, not even the folder; then writes
// config.resolved.toml, then curve.csv while the test runs, VTK snapshots, final.sample and
// summary.json last (all atomically), so a folder with a summary.json holds a finished run.
#include <filesystem>

#include "staircase/experiment/progress_line.hpp"
#include "staircase/io/config.hpp"

namespace staircase::experiment {

// Exit status of a run for scripts: 0 done, 3 the test ended without reaching its goal (for example
// a compression that ran out of steps before equilibrium; summary.json says why).
inline constexpr int kRunIncomplete = 3;

// resume_dir (biaxial_sic, triaxial_src): continue the run whose checkpoint is in that folder (it
// must be out_dir), exactly; refused with core::InputError when there is no checkpoint or the
// configuration differs from the checkpoint's (experiment/checkpoint.hpp).
// observer: gets the progress line about ten times a second, whatever output.progress says; an
// exception it throws ends the run there and leaves the folder as a killed run would (no
// summary.json), then propagates.
int run_experiment(const io::Config& config, const std::filesystem::path& out_dir,
                   const std::filesystem::path& resume_dir = {}, const ProgressLine::Observer& observer = {});

}  // namespace staircase::experiment
