#pragma once
// The folder of an ensemble (`staircase ensemble --out DIR`, docs/formats.md "Ensemble folder"):
//   DIR/config.resolved.toml   the base configuration (sample.seed = the base seed)
//   DIR/ensemble.json          the manifest: how it was started, each sample's seed and status
//   DIR/ensemble.log           plain log, one line per sample started or ended
//   DIR/samples/NNNN/          sample k (4 digits or more): a `staircase run` result folder, plus
//                              log.txt (the run's output) and status.json (how the run ended)
//   DIR/statistics/            curve_statistics.csv, scalars.csv, scalars.json, samples.csv,
//                              fluctuations.json (write_ensemble_statistics)
// A sample is finished when its summary.json exists and parses: summary.json is written last and
// atomically by the run, so such a folder is never recomputed.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "staircase/study/curve_statistics.hpp"

namespace staircase::study {

inline constexpr const char* kEnsembleManifest = "ensemble.json";
inline constexpr const char* kEnsembleFormat = "staircase ensemble 1";
inline constexpr const char* kEnsembleLog = "ensemble.log";
inline constexpr const char* kSampleLog = "log.txt";
inline constexpr const char* kSampleStatus = "status.json";
inline constexpr const char* kSampleProgress = "progress.txt";

std::string sample_name(long long index);  // "0007"
std::filesystem::path sample_folder(const std::filesystem::path& ensemble, long long index);

// The summary.json of a finished sample, or nothing (missing, or not a JSON object).
std::optional<nlohmann::json> finished_summary(const std::filesystem::path& sample_folder);

// Indices of the folders DIR/samples/NNNN that exist, ascending.
std::vector<long long> sample_indices(const std::filesystem::path& ensemble);

struct StatisticsChoice {
  GridChoice grid;                   // the grid of curve_statistics.csv
  double fluctuation_eps_1_max = 0.02;
};

struct StatisticsRecord {
  int samples = 0;            // finished and complete: those the scalar statistics are over
  int incomplete = 0;         // finished with "complete": false, left out of the scalars
  int incomplete_curves = 0;  // of those, SIC tests ended at their peak: their curves count
  int curves = 0;             // curves in the curve statistics (complete samples with a curve.csv, and those)
  std::vector<std::string> files;  // written, relative to DIR
};

// Statistics over every complete sample of DIR/samples into DIR/statistics (each file atomically;
// the curves also of the incomplete SIC tests, up to the peak where they ended;
// a file whose statistics cannot be formed, e.g. curves without samples, is not written and any old
// one removed). Throws core::InputError if DIR is not an ensemble folder.
StatisticsRecord write_ensemble_statistics(const std::filesystem::path& ensemble, const StatisticsChoice& choice);

}  // namespace staircase::study
