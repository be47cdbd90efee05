#pragma once
// The subcommands of the staircase tool, each in its own file; main.cpp wires them into CLI11.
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

}  // namespace staircase::cli
