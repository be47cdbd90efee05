#include "staircase/analysis/stair_detection.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

namespace staircase::analysis {

FirstStair first_stair(const std::vector<double>& q_rows, const std::vector<double>& eps_1_rows, double ratio, int window,
                       std::optional<UnfinishedIncrement> unfinished) {
  FirstStair stair;
  std::vector<double> q(q_rows.begin(), q_rows.begin() + static_cast<long>(std::min(q_rows.size(), eps_1_rows.size())));
  std::vector<double> eps_1(eps_1_rows.begin(), eps_1_rows.begin() + static_cast<long>(q.size()));
  if (unfinished) {  // its step so far enters as the last one: a lower bound of the real one
    q.push_back(unfinished->q);
    eps_1.push_back(unfinished->eps_1);
  }
  const std::size_t n = q.size();
  const std::size_t least = 3;  // previous steps needed for a typical one
  std::vector<double> recent;
  for (std::size_t k = 1; k < n; ++k) {
    const double step = eps_1[k] - eps_1[k - 1];
    if (k > least) {
      const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(window), k - 1);
      recent.assign(eps_1.begin() + static_cast<long>(k - 1 - count), eps_1.begin() + static_cast<long>(k));
      std::vector<double> steps(count);
      for (std::size_t i = 0; i < count; ++i) steps[i] = recent[i + 1] - recent[i];
      std::nth_element(steps.begin(), steps.begin() + static_cast<long>(count / 2), steps.end());
      const double typical = steps[count / 2];
      if (typical > 0.0 && step > ratio * typical) {
        stair.found = true;
        stair.q = q[k];
        stair.q_before = q[k - 1];
        stair.strain_step = step;
        stair.typical_step = typical;
        stair.unfinished = unfinished && k + 1 == n;
        return stair;
      }
    }
  }
  return stair;
}

namespace {

// The rows of the first loading branch of a curve.csv text: those of stage "loading" up to the
// first other stage (all rows if there is no stage column).
struct LoadingBranch {
  std::vector<double> q, eps_1, peak_kinetic_energy;
  bool has_strain = false, has_energy = false;
  bool ended = false;  // another stage followed: an unfinished increment is not the next of this branch
};

LoadingBranch read_loading_branch(std::string_view csv) {
  LoadingBranch branch;
  auto next_line = [&csv](std::string_view& line) {
    if (csv.empty()) return false;
    const std::size_t end = csv.find('\n');
    line = csv.substr(0, end);
    csv = end == std::string_view::npos ? std::string_view() : csv.substr(end + 1);
    return true;
  };
  auto fields = [](std::string_view line) {
    std::vector<std::string_view> out;
    for (std::size_t start = 0;;) {
      const std::size_t comma = line.find(',', start);
      out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
      if (comma == std::string_view::npos) return out;
      start = comma + 1;
    }
  };
  std::string_view line;
  if (!next_line(line)) return branch;
  const auto header = fields(line);
  const auto index = [&](std::string_view name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int q_column = index("q_over_p"), strain_column = index("eps_1"), energy_column = index("peak_kinetic_energy");
  const int stage_column = index("stage");
  if (q_column < 0) return branch;
  branch.has_strain = strain_column >= 0;
  branch.has_energy = energy_column >= 0;
  const auto number = [](std::string_view field) { return std::strtod(std::string(field).c_str(), nullptr); };
  while (next_line(line)) {
    if (line.empty()) continue;
    const auto f = fields(line);
    if (f.size() != header.size()) break;
    if (stage_column >= 0 && f[static_cast<std::size_t>(stage_column)] != "loading") {
      branch.ended = true;
      break;
    }
    branch.q.push_back(number(f[static_cast<std::size_t>(q_column)]));
    if (branch.has_strain) branch.eps_1.push_back(number(f[static_cast<std::size_t>(strain_column)]));
    if (branch.has_energy) branch.peak_kinetic_energy.push_back(number(f[static_cast<std::size_t>(energy_column)]));
  }
  return branch;
}

}  // namespace

FirstStair first_stair_of_curve(std::string_view csv, double ratio, int window, std::optional<UnfinishedIncrement> unfinished) {
  const LoadingBranch branch = read_loading_branch(csv);
  if (!branch.has_strain) return {};
  return first_stair(branch.q, branch.eps_1, ratio, window, branch.ended ? std::nullopt : unfinished);
}

FirstBurst first_burst(const std::vector<double>& q, const std::vector<double>& peak_kinetic_energy, double ratio, int window) {
  FirstBurst burst;
  const std::size_t n = std::min(q.size(), peak_kinetic_energy.size());
  const std::size_t least = 3;  // previous peaks needed for a typical one
  std::vector<double> recent;
  for (std::size_t k = 1; k < n; ++k) {
    recent.clear();
    for (std::size_t i = k - std::min<std::size_t>(static_cast<std::size_t>(window), k); i < k; ++i)
      if (peak_kinetic_energy[i] > 0.0) recent.push_back(peak_kinetic_energy[i]);
    if (recent.size() < least) continue;
    std::nth_element(recent.begin(), recent.begin() + static_cast<long>(recent.size() / 2), recent.end());
    const double typical = recent[recent.size() / 2];
    if (peak_kinetic_energy[k] > ratio * typical) {
      burst.found = true;
      burst.q = q[k];
      burst.q_before = q[k - 1];
      burst.peak_energy = peak_kinetic_energy[k];
      burst.typical_energy = typical;
      return burst;
    }
  }
  return burst;
}

FirstBurst first_burst_of_curve(std::string_view csv, double ratio, int window) {
  const LoadingBranch branch = read_loading_branch(csv);
  if (!branch.has_energy) return {};
  return first_burst(branch.q, branch.peak_kinetic_energy, ratio, window);
}

}  // namespace staircase::analysis
