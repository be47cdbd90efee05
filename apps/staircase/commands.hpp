#pragma once
// The subcommands of the staircase tool, each in its own file; main.cpp wires them into CLI11.
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace staircase::cli {

struct RunArgs {
  std::string experiment;  // empty: the embedded default experiment
  std::string out = "results";
  bool out_given = false;  // --out on the command line (with --resume, the default is the resumed folder)
  std::string resume;      // --resume DIR: continue the run whose checkpoint is in DIR
  std::vector<std::string> sets;
};
int run_command(const RunArgs& args);

struct BenchArgs {
  std::string sample;
  long long steps = 2000;
  int threads = 0;
  double time_step = 0.0;
  std::vector<std::string> sets;
};
int bench_dem_command(const BenchArgs& args);

int keys_command(bool markdown);

struct DisplacementArgs {
  std::string from, to;       // two sample files of the same grains
  std::string out = "displacements";
  double bin_width = 0.0;     // 0: half the mean diameter
  double max_distance = 0.0;  // 0: half the smallest cell side
};
int displacements_command(const DisplacementArgs& args);
// The grid and range of an ensemble's statistics (study/ensemble_folder.hpp).
struct StatisticsArgs {
  std::string dir;
  std::string grid = "eps_1";
  std::optional<double> grid_from, grid_to;
  double grid_step = 0.0;          // 0: (to - from) / 200
  double fluctuation_max = 0.02;   // fluctuations averaged over 0 <= eps_1 <= this
};
int statistics_command(const StatisticsArgs& args);

// Exit status of an ensemble with samples that failed (no summary.json) or were never run.
inline constexpr int kEnsembleFailures = 4;

struct EnsembleArgs : StatisticsArgs {
  std::string experiment;  // empty: the embedded default experiment
  long long samples = 0;
  std::string out;
  std::vector<std::string> sets;
  int jobs = 0;  // 0: the cores of the machine (1 per rank under mpirun)
};
int ensemble_command(const EnsembleArgs& args);

struct ScalingArgs {
  std::vector<std::string> dirs;
  std::string out;
};
int scaling_command(const ScalingArgs& args);

// `staircase report DIR` (report_command.cpp) and `staircase reproduce` (reproduce_command.cpp).
struct ReportArgs {
  std::string dir;
};
int report_command(const ReportArgs& args);

struct ReproduceArgs {
  std::string scale = "quick";  // a scale of studies/reproduce.toml: smoke (tests), quick, paper
  std::string out;              // default results/SCALE
  std::string plan;             // default studies/reproduce.toml of the source tree
  int jobs = 0;                 // samples at once (0: the cores)
  bool list = false;            // print the ensemble commands instead of running them
};
int reproduce_command(const ReproduceArgs& args);

}  // namespace staircase::cli
