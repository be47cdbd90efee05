#pragma once
// Files of the source tree the study commands need at run time (studies/*.toml, scripts/report.py),
// found next to the executable (build/apps/staircase/staircase -> the checkout; bin/ -> share/staircase)
// or in the source tree it was built from.
#include <filesystem>
#include <string>
#include <vector>

namespace staircase::cli {

// The first of the candidate locations of `relative` (e.g. "scripts/report.py") that exists; throws
// core::InputError naming every place looked at when none does.
std::filesystem::path find_project_file(const std::string& relative);

// Starts this executable with argv (argv[0] is only its name), stdout and stderr inherited (so the
// progress lines of a child ensemble reach the terminal), and waits: its exit code, 128 + signal if killed.
int run_self(const std::vector<std::string>& argv);
// The same for another program (an absolute path); quiet: its stdout and stderr go to /dev/null.
int run_program(const std::string& path, const std::vector<std::string>& argv, bool quiet = false);

}  // namespace staircase::cli
