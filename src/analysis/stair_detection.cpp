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

FirstStair first_stair_of_curve(std::string_view csv, double ratio, int window, std::optional<UnfinishedIncrement> unfinished) {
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
  if (!next_line(line)) return {};
  const auto header = fields(line);
  const auto index = [&](std::string_view name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int q_column = index("q_over_p"), strain_column = index("eps_1"), stage_column = index("stage");
  if (q_column < 0 || strain_column < 0) return {};
  std::vector<double> q, eps_1;
  bool branch_ended = false;  // an unloading row ends the first branch: the unfinished increment is not its next
  while (next_line(line)) {
    if (line.empty()) continue;
    const auto f = fields(line);
    if (static_cast<int>(f.size()) != static_cast<int>(header.size())) break;
    if (stage_column >= 0 && f[static_cast<std::size_t>(stage_column)] != "loading") {
      branch_ended = true;
      break;
    }
    q.push_back(std::strtod(std::string(f[static_cast<std::size_t>(q_column)]).c_str(), nullptr));
    eps_1.push_back(std::strtod(std::string(f[static_cast<std::size_t>(strain_column)]).c_str(), nullptr));
  }
  return first_stair(q, eps_1, ratio, window, branch_ended ? std::nullopt : unfinished);
}

}  // namespace staircase::analysis
