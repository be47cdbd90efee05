#include <cstdio>

#include "commands.hpp"
#include "staircase/experiment/run_experiment.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/io/config.hpp"

namespace staircase::cli {

int run_command(const RunArgs& args) {
  io::Config config = args.experiment.empty()
                          ? io::Config::parse(io::embedded_default_experiment(), "<embedded default>", args.sets)
                          : io::Config::from_file(args.experiment, args.sets);
  config = experiment::with_sample_from_resolved(config, args.experiment);
  const std::string out = !args.resume.empty() && !args.out_given ? args.resume : args.out;
  const int status = experiment::run_experiment(config, out, args.resume);
  std::printf("staircase: results in %s (%s)\n", out.c_str(),
              status == 0 ? "complete" : "incomplete: see summary.json");
  return status;
}

}  // namespace staircase::cli
