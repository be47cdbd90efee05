// `staircase report DIR`: the figures and pages of a results folder (ensembles and single runs),
// drawn by scripts/report.py with Debian's matplotlib (/usr/bin/python3; the python3 on PATH may lack it).
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "staircase/core/errors.hpp"
#include "study_files.hpp"

namespace staircase::cli {

namespace fs = std::filesystem;

int report_command(const ReportArgs& args) {
  if (!fs::is_directory(args.dir)) throw core::InputError(fmt::format("report: {} is not a folder", args.dir));
  const char* env = std::getenv("STAIRCASE_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  if (!fs::exists(python))
    throw core::InputError(fmt::format("report: {} is missing (install the Debian package python3-matplotlib: "
                                     "scripts/setup-debian.sh)", python));
  if (run_program(python, {python, "-c", "import matplotlib"}, true) != 0)
    throw core::InputError(fmt::format("report: {} cannot import matplotlib (install the Debian package "
                                     "python3-matplotlib: scripts/setup-debian.sh)", python));
  const fs::path script = find_project_file("scripts/report.py");
  return run_program(python, {python, script.string(), args.dir});
}

}  // namespace staircase::cli
