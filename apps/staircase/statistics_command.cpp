// `staircase statistics DIR`: the statistics of an ensemble folder again, e.g. on another grid.
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "staircase/study/ensemble_folder.hpp"

namespace staircase::cli {

int statistics_command(const StatisticsArgs& args) {
  study::StatisticsChoice choice;
  choice.grid.column = args.grid;
  choice.grid.from = args.grid_from.value_or(std::nan(""));
  choice.grid.to = args.grid_to.value_or(std::nan(""));
  choice.grid.step = args.grid_step;
  choice.fluctuation_eps_1_max = args.fluctuation_max;
  const auto record = study::write_ensemble_statistics(args.dir, choice);
  std::printf("staircase: statistics over %d samples (%d incomplete left out, %d curves, %d of them of SIC tests ended at "
              "their peak) in %s/statistics\n",
              record.samples, record.incomplete, record.curves, record.incomplete_curves, args.dir.c_str());
  return 0;
}

}  // namespace staircase::cli
