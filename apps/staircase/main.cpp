// staircase: quasistatic mechanics of granular materials. Exit codes: 0 done, 1 internal error,
// 2 bad input (message names what is wrong), 3 the test ended without reaching its goal, 4 (ensemble)
// some samples failed.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "staircase/dynamics/state_guard.hpp"
#include "staircase/core/errors.hpp"

namespace {

// Option values above zero (`strict`) or at least zero. CLI11's own range checks print the largest
// double as the bound; these say it in words.
CLI::Validator sign_check(bool strict) {
  const std::string words = strict ? "positive" : "zero or more";
  return CLI::Validator(
      [strict, words](std::string& text) -> std::string {
        double v = 0.0;
        try {
          v = std::stod(text);
        } catch (const std::exception&) {
          return std::string();  // not a number: the option's own conversion says so
        }
        return (strict ? v > 0.0 : v >= 0.0) ? std::string() : "value " + text + " must be " + words;
      },
      words);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace staircase;
  const CLI::Validator positive = sign_check(true), non_negative = sign_check(false);
  CLI::App app{"staircase: quasistatic deformation of granular packings (DEM and static methods)"};
  app.require_subcommand(1);

  cli::RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "run one experiment file (the embedded default if none is given)");
  run_cmd->add_option("experiment", run.experiment, "experiment file (TOML)");
  auto* out_option = run_cmd->add_option("--out", run.out, "result folder")->capture_default_str();
  run_cmd->add_option("--resume", run.resume,
                      "continue the killed biaxial_sic or triaxial_src run in this folder from its checkpoint "
                      "(same experiment and --set options; --out defaults to it)");
  run_cmd->add_option("--set", run.sets, "override a key: --set section.key=value (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

  cli::BenchArgs bench;
  auto* bench_cmd = app.add_subcommand("bench", "timing runs");
  auto* dem_cmd = bench_cmd->add_subcommand("dem", "time the DEM force loop and integrator on a sample");
  bench_cmd->require_subcommand(1);
  dem_cmd->add_option("--sample", bench.sample, "sample (.sample) or LAMMPS data file")->required();
  dem_cmd->add_option("--steps", bench.steps, "time steps to time")->check(positive)->capture_default_str();
  dem_cmd->add_option("--threads", bench.threads, "OpenMP threads (0: default)")->check(non_negative);
  dem_cmd->add_option("--dt", bench.time_step, "time step (0: from the experiment defaults)")->check(non_negative);
  dem_cmd->add_option("--set", bench.sets, "override an experiment key (contact law, damping, skin ...)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

  bool markdown = false;
  auto* keys_cmd = app.add_subcommand("keys", "list every experiment key with its unit, defaults and meaning");
  keys_cmd->add_flag("--markdown", markdown, "as a Markdown table (docs/config.md)");

  cli::DisplacementArgs moved;
  auto* displacements_cmd = app.add_subcommand(
      "displacements", "non-affine displacements between two samples of the same grains and their correlation length");
  displacements_cmd->add_option("from", moved.from, "the earlier state (.sample)")->required();
  displacements_cmd->add_option("to", moved.to, "the later state (.sample)")->required();
  displacements_cmd->add_option("--out", moved.out, "result folder")->capture_default_str();
  displacements_cmd->add_option("--bin", moved.bin_width, "bin width of C(r) [length] (0: half the mean diameter)")
      ->check(non_negative);
  displacements_cmd->add_option("--max-r", moved.max_distance, "largest distance of C(r) [length] (0: half the cell)")
      ->check(non_negative);
  // Ensembles and their statistics (docs/usage.md "Ensembles and statistics", docs/cli.md).
  cli::EnsembleArgs ensemble;
  auto add_statistics_options = [&](CLI::App* cmd, cli::StatisticsArgs& a) {
    cmd->add_option("--grid", a.grid, "column of curve.csv the curves are resampled on (eps_1, q_over_p ...)")
        ->capture_default_str();
    cmd->add_option("--grid-from", a.grid_from, "first grid value (default: the smallest first value of the curves)");
    cmd->add_option("--grid-to", a.grid_to, "last grid value (default: the largest value the curves reach)");
    cmd->add_option("--grid-step", a.grid_step, "grid step (0: 200 intervals)")
        ->check(non_negative)
        ->capture_default_str();
    cmd->add_option("--fluctuation-max", a.fluctuation_max,
                    "fluctuations.json: standard deviations averaged over 0 <= eps_1 <= this")
        ->check(positive)
        ->capture_default_str();
  };
  auto* ensemble_cmd = app.add_subcommand("ensemble", "prepare and test K samples of one experiment (seeds from sample.seed), "
                                                      "in parallel processes and under mpirun; statistics at the end");
  ensemble_cmd->add_option("experiment", ensemble.experiment, "experiment file (TOML; the embedded default if none)");
  ensemble_cmd->add_option("--samples", ensemble.samples, "number of samples K")->check(positive)->required();
  ensemble_cmd->add_option("--out", ensemble.out, "ensemble folder")->required();
  ensemble_cmd->add_option("--jobs", ensemble.jobs, "samples run at once on this machine (0: its cores; 1 per rank under mpirun)")
      ->check(non_negative)
      ->capture_default_str();
  ensemble_cmd->add_option("--set", ensemble.sets, "override a key of every sample: --set section.key=value (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  add_statistics_options(ensemble_cmd, ensemble);
  cli::StatisticsArgs statistics;
  auto* statistics_cmd = app.add_subcommand("statistics", "write the statistics of an ensemble folder again (other grid)");
  statistics_cmd->add_option("dir", statistics.dir, "ensemble folder")->required();
  add_statistics_options(statistics_cmd, statistics);
  cli::ScalingArgs scaling;
  auto* scaling_cmd = app.add_subcommand("scaling", "fit the decay with N of the fluctuations of several ensembles");
  scaling_cmd->add_option("dirs", scaling.dirs, "ensemble folders (one per N)")->required();
  scaling_cmd->add_option("--out", scaling.out, "result file (JSON)")->required();

  // The studies of docs/studies.md and their report (docs/usage.md "Studies and the main job").
  cli::ReportArgs report;
  auto* report_cmd = app.add_subcommand("report", "figures (PNG), report.md and report.html of a results folder");
  report_cmd->add_option("dir", report.dir, "results folder (ensembles, single runs)")->required();
  cli::ReproduceArgs reproduce;
  auto* reproduce_cmd = app.add_subcommand("reproduce", "run the studies of studies/reproduce.toml at a scale, then the report");
  reproduce_cmd->add_option("--scale", reproduce.scale, "smoke (seconds, tests), quick (minutes), paper (the study's sizes)")
      ->capture_default_str();
  reproduce_cmd->add_option("--out", reproduce.out, "results folder (default results/SCALE)");
  reproduce_cmd->add_option("--jobs", reproduce.jobs, "samples at once (0: the cores)")
      ->check(non_negative)
      ->capture_default_str();
  reproduce_cmd->add_option("--plan", reproduce.plan, "plan file (default: studies/reproduce.toml of the source tree)");
  reproduce_cmd->add_flag("--list", reproduce.list, "print the staircase ensemble commands of the scale, run nothing");

  // CLI11 answers a mistyped subcommand with "A subcommand is required": name it and the choices.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::fprintf(stderr, "staircase: error: unknown subcommand '%s' (one of: %s)\n", argv[1], names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
    run.out_given = out_option->count() > 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*run_cmd) return cli::run_command(run);
    if (*dem_cmd) return cli::bench_dem_command(bench);
    if (*keys_cmd) return cli::keys_command(markdown);
    if (*displacements_cmd) return cli::displacements_command(moved);
    if (*ensemble_cmd) return cli::ensemble_command(ensemble);
    if (*statistics_cmd) return cli::statistics_command(statistics);
    if (*scaling_cmd) return cli::scaling_command(scaling);
    if (*report_cmd) return cli::report_command(report);
    if (*reproduce_cmd) return cli::reproduce_command(reproduce);
  } catch (const core::InputError& e) {
    std::fprintf(stderr, "staircase: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "staircase: error: %s\n", e.what());
    return 2;
  } catch (const dynamics::StateBlowUp& e) {
    std::fprintf(stderr, "staircase: the run ended: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "staircase: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
