#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "staircase/experiment/run_experiment.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/io/config.hpp"

namespace staircase::cli {

int run_command(const RunArgs& args) {
  io::Config config = args.experiment.empty()
                          ? io::Config::parse(io::embedded_default_experiment(), "<embedded default>", args.sets)
                          : io::Config::from_file(args.experiment, args.sets);
  std::string from = config.text("sample.from");
  if (!from.empty()) {
    std::vector<std::string> resolved;
    // A relative path is taken from the current folder, else from the experiment file's folder.
    const std::filesystem::path path(from);
    if (path.is_relative() && !std::filesystem::exists(path) && !args.experiment.empty()) {
      const auto beside = std::filesystem::path(args.experiment).parent_path() / path;
      if (std::filesystem::exists(beside)) {
        from = beside.lexically_normal().string();
        resolved.push_back("sample.from=\"" + from + "\"");
      }
    }
    // The file decides the dimension unless the experiment says it (and with it the defaults).
    if (!config.is_set("sample.dim")) resolved.push_back("sample.dim=" + std::to_string(experiment::detect_sample_dimension(from)));
    if (!resolved.empty()) config = config.with_overrides(resolved);
  }
  const std::string out = !args.resume.empty() && !args.out_given ? args.resume : args.out;
  const int status = experiment::run_experiment(config, out, args.resume);
  std::printf("staircase: results in %s (%s)\n", out.c_str(),
              status == 0 ? "complete" : "incomplete: see summary.json");
  return status;
}

}  // namespace staircase::cli
