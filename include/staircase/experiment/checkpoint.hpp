#pragma once
// Checkpoints of the long loading tests (biaxial_sic, triaxial_src) and `staircase run --resume`.
//
// A checkpoint is one file, DIR/checkpoint.json, written atomically (io::write_file_atomically), so
// that a run killed at any moment leaves either the previous checkpoint or the new one, whole. It
// holds everything a run needs to go on as if it had never stopped:
//   - the resolved configuration of the run (a resume with another configuration is refused);
//   - the system, as the text of a sample file written just after a rebuild of the neighbour list
//     (io::checkpoint), so that io::resume continues the dynamics bit for bit;
//   - the state of the test runner at that point (loading::SicProgress or loading::SrcProgress),
//     taken only where it is small: at the end of a SIC increment (an equilibrium state) and at a
//     row of an SRC test;
//   - the set of contacts a frozen (NCC) list allows, which a sample file cannot hold;
//   - the text of curve.csv so far, the VTK series so far, the preparation record, the wall time.
// Doubles are written as C99 hexadecimal floats (exact).
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "staircase/io/config.hpp"

namespace staircase::experiment {

inline constexpr const char* kCheckpointFileName = "checkpoint.json";
inline constexpr const char* kCheckpointFormat = "staircase checkpoint 1";

struct Checkpoint {
  std::string test;              // test.kind
  std::string config;            // Config::resolved_toml() of the run
  long long steps = 0;           // System::steps at the checkpoint
  double wall_seconds = 0.0;     // wall time of the run up to the checkpoint, earlier sessions included
  nlohmann::json runner;         // the runner's progress, see sic_progress_json / src_progress_json
  bool frozen = false;           // NCC: the frozen contact set below applies
  std::vector<std::uint64_t> frozen_pairs;
  std::vector<std::uint64_t> frozen_walls;
  std::vector<double> vtk_times;  // snapshots of the VTK series so far
  long long next_vtk = 0;         // step of the next periodic snapshot
  long long last_vtk_step = -1;   // step of the last snapshot
  nlohmann::json preparation;     // summary.json's "preparation" (null if the test started from a file)
  std::string curve;              // curve.csv so far
  std::string sample;             // the system, as a sample file
};

std::filesystem::path checkpoint_path(const std::filesystem::path& dir);

// Writes DIR/checkpoint.json atomically.
void write_checkpoint(const std::filesystem::path& dir, const Checkpoint& checkpoint);

// Reads DIR/checkpoint.json for `--resume DIR`; throws core::InputError when DIR has none (or a
// finished run, whose checkpoint is removed), or when it is not a checkpoint this build can read.
Checkpoint read_checkpoint(const std::filesystem::path& dir);
// The content of a checkpoint file; `source` names it in the messages.
Checkpoint parse_checkpoint(const std::string& text, const std::string& source);

// Throws core::InputError naming the keys whose values differ between the configuration the checkpoint
// was made with and `config`. output.progress and integration.threads, which change nothing in the
// results (a run is the same bit for bit on every thread count), may differ.
void check_same_config(const Checkpoint& checkpoint, const io::Config& config, const std::filesystem::path& dir);

// The values of a config.resolved.toml text by "section.key" (the text after " = ", comment removed).
std::map<std::string, std::string> resolved_values(const std::string& resolved_toml);

// The keys whose values differ between two resolved configurations (output.progress and
// integration.threads change no result and are ignored), as "key = now (LABEL: before), ..." with
// at most 8 named; empty when they agree.
std::string config_differences(const std::string& before_toml, const std::string& now_toml, const std::string& label);

// Exact text of a double (hexadecimal float) and back.
std::string exact_double(double x);
double parse_exact_double(const nlohmann::json& value, const std::string& what);

}  // namespace staircase::experiment
