#include "staircase/study/ensemble_folder.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "staircase/experiment/checkpoint.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/study/scalar_statistics.hpp"

namespace staircase::study {
namespace {

std::optional<nlohmann::json> read_json_object(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  try {
    auto j = nlohmann::json::parse(text.str());
    if (j.is_object()) return j;
  } catch (const nlohmann::json::exception&) {
  }
  return std::nullopt;
}

nlohmann::json json_number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::string csv_number(double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{:.10g}", x); }

}  // namespace

std::string sample_name(long long index) { return fmt::format("{:04d}", index); }

std::filesystem::path sample_folder(const std::filesystem::path& ensemble, long long index) {
  return ensemble / "samples" / sample_name(index);
}

std::optional<nlohmann::json> finished_summary(const std::filesystem::path& folder) {
  return read_json_object(folder / "summary.json");
}

std::vector<long long> sample_indices(const std::filesystem::path& ensemble) {
  std::set<long long> found;
  std::error_code ec;
  const auto samples = ensemble / "samples";
  if (!std::filesystem::is_directory(samples, ec)) return {};
  for (const auto& entry : std::filesystem::directory_iterator(samples, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory(ec) || name.size() < 4 || name.find_first_not_of("0123456789") != std::string::npos) continue;
    found.insert(std::stoll(name));
  }
  return {found.begin(), found.end()};
}

StatisticsRecord write_ensemble_statistics(const std::filesystem::path& ensemble, const StatisticsChoice& choice) {
  std::error_code ec;
  if (!std::filesystem::exists(ensemble / kEnsembleManifest, ec) && !std::filesystem::is_directory(ensemble / "samples", ec))
    throw core::InputError(fmt::format("{}: not an ensemble folder (no {} and no samples/)", ensemble.string(), kEnsembleManifest));
  StatisticsRecord record;
  std::vector<std::map<std::string, double>> scalars;
  std::vector<Curve> curves;
  std::vector<long long> used;
  std::vector<std::string> seeds;
  bool stress_controlled = true;  // every curve from a biaxial_sic test: its load columns read as a staircase
  for (long long k : sample_indices(ensemble)) {
    const auto folder = sample_folder(ensemble, k);
    const auto summary = finished_summary(folder);
    if (!summary) continue;
    // The seed the run used (its resolved configuration, there even when the ensemble was killed
    // before it wrote the sample's status.json).
    std::ifstream config(folder / "config.resolved.toml", std::ios::binary);
    std::ostringstream config_text;
    config_text << config.rdbuf();
    const auto values = experiment::resolved_values(config_text.str());
    const auto kind = values.find("test.kind");
    const bool sic = kind != values.end() && kind->second.find("biaxial_sic") != std::string::npos;
    const bool has_curve = std::filesystem::exists(folder / "curve.csv", ec);
    if (!summary->value("complete", true)) {
      ++record.incomplete;
      // A stress-controlled test that ends at its peak (an increment that found no equilibrium) is
      // incomplete, yet every row of its curve is an equilibrium state. Its curve counts up to
      // there, as the grid reading counts each sample where it reaches a point: left out whole,
      // the weaker samples, which peak first, would bias the mean curves at every strain.
      if (sic && has_curve) {
        Curve curve = read_curve_csv(folder / "curve.csv");
        if (curve.rows() > 0) {  // none where the preparation itself ran out of time steps
          curves.push_back(std::move(curve));
          ++record.incomplete_curves;
        }
      }
      continue;
    }
    ++record.samples;
    used.push_back(k);
    scalars.push_back(flatten_numbers(*summary));
    const auto seed = values.find("sample.seed");
    seeds.push_back(seed == values.end() ? std::string() : seed->second);
    if (has_curve) {
      curves.push_back(read_curve_csv(folder / "curve.csv"));
      stress_controlled = stress_controlled && sic;
    }
  }
  record.curves = static_cast<int>(curves.size());
  const auto out = ensemble / "statistics";
  std::filesystem::create_directories(out);
  auto put = [&](const std::string& name, const std::string& text) {
    io::write_file_atomically(out / name, text);
    record.files.push_back("statistics/" + name);
  };
  auto drop = [&](const std::string& name) { std::filesystem::remove(out / name, ec); };

  // Scalars: the table over samples, and one row per sample.
  const ScalarStatistics table = scalar_statistics(scalars);
  put("scalars.csv", format_scalars_csv(table));
  put("scalars.json", scalars_json(table).dump(2) + "\n");
  std::string rows = "sample,seed";
  for (const auto& [key, unused] : table.keys) rows += "," + key;
  rows += '\n';
  for (std::size_t i = 0; i < scalars.size(); ++i) {
    rows += fmt::format("{},{}", sample_name(used[i]), seeds[i]);
    for (const auto& [key, unused] : table.keys) {
      const auto it = scalars[i].find(key);
      rows += ',';
      if (it != scalars[i].end()) rows += csv_number(it->second);
    }
    rows += '\n';
  }
  put("samples.csv", rows);

  // Curves on the common grid, and the fluctuations of docs/studies.md, study 3.
  bool grid_ok = !curves.empty();
  for (const Curve& c : curves) grid_ok = grid_ok && c.column(choice.grid.column) >= 0;
  if (!curves.empty() && !grid_ok)
    throw core::InputError(fmt::format("--grid {}: not a numeric column of every sample's curve.csv", choice.grid.column));
  const std::vector<std::string> held =
      stress_controlled && !curves.empty() ? stress_columns(curves.front()) : std::vector<std::string>{};
  if (grid_ok) {
    const auto grid = grid_for(curves, choice.grid);
    put("curve_statistics.csv", format_curve_statistics_csv(curve_statistics(curves, choice.grid.column, grid, held)));
  } else {
    drop("curve_statistics.csv");
  }
  bool fluct_ok = !curves.empty();
  for (const Curve& c : curves) fluct_ok = fluct_ok && c.column("eps_1") >= 0 && c.column("q_over_p") >= 0 && c.column("eps_v") >= 0;
  if (fluct_ok) {
    const Fluctuations f = fluctuations(curves, choice.fluctuation_eps_1_max, 200, held);
    const auto n = table.keys.count("n") ? table.keys.at("n").mean() : std::nan("");
    nlohmann::json j = {{"n", json_number(n)},
                        {"samples", f.samples},
                        {"eps_1_min", 0.0},
                        {"eps_1_max", f.eps_1_max},
                        {"intervals", f.intervals},
                        {"points", f.points},
                        {"covered_eps_1", f.covered_eps_1},
                        {"min_count", f.min_count},
                        {"max_count", f.max_count},
                        {"std_q_over_p", json_number(f.std_q_over_p)},
                        {"std_eps_v", json_number(f.std_eps_v)},
                        {"interpolation", held.empty() ? "linear" : "stress steps"},
                        {"held_columns", held}};
    put("fluctuations.json", j.dump(2) + "\n");
  } else {
    drop("fluctuations.json");
  }
  return record;
}

}  // namespace staircase::study
