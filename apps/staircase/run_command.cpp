#include <cstdio>

#include "commands.hpp"
#include "staircase/experiment/run_experiment.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/sample_loader.hpp"

namespace staircase::cli {

int run_command(const RunArgs& args) {
  io::Config config = args.experiment.empty()
                          ? io::Config::parse(io::embedded_default_experiment(), "<embedded default>", args.sets)
                          : io::Config::from_file(args.experiment, args.sets);
  // A sample file decides the dimension unless the experiment says it.
  if (!config.text("sample.from").empty() && !config.is_set("sample.dim")) {
    std::vector<std::string> sets = args.sets;
    sets.insert(sets.begin(), "sample.dim=" + std::to_string(io::detect_sample_dimension(config.text("sample.from"))));
    config = args.experiment.empty() ? io::Config::parse(io::embedded_default_experiment(), "<embedded default>", sets)
                                     : io::Config::from_file(args.experiment, sets);
  }
  const int status = experiment::run_experiment(config, args.out);
  std::printf("staircase: results in %s (%s)\n", args.out.c_str(),
              status == 0 ? "complete" : "incomplete: see summary.json");
  return status;
}

}  // namespace staircase::cli
