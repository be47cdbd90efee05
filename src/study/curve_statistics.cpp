#include "staircase/study/curve_statistics.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"
#include "staircase/study/running_statistics.hpp"

namespace staircase::study {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool parse_number(std::string_view text, double& value) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\r')) text.remove_suffix(1);
  if (text.empty()) return false;
  if (text == "nan") {
    value = kNaN;
    return true;
  }
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string number(double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{:.10g}", x); }

// Value of column `values` at grid point g on the first segment of `x` that brackets g (header);
// held: the staircase of a load column (the later row's value inside the segment).
double first_passage(const std::vector<double>& x, const std::vector<double>& values, double g, bool held = false) {
  const std::size_t n = x.size();
  if (n == 1) return x[0] == g ? values[0] : kNaN;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = x[i], b = x[i + 1];
    if (!(std::min(a, b) <= g && g <= std::max(a, b))) continue;
    if (a == b || g == a) return values[i];
    if (held) return values[i + 1];
    const double t = (g - a) / (b - a);
    return values[i] + t * (values[i + 1] - values[i]);
  }
  return kNaN;
}

}  // namespace

int Curve::column(std::string_view name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

Curve parse_curve_csv(std::string_view text, const std::string& origin) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    if (end > start) lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (lines.empty()) throw core::InputError(fmt::format("{}: empty, expected a header line of column names", origin));
  const auto header = split(lines[0]);
  const std::size_t width = header.size();
  std::vector<std::vector<double>> values(width);
  std::vector<bool> numeric(width, true);
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto fields = split(lines[r]);
    if (fields.size() != width)
      throw core::InputError(fmt::format("{}, line {}: {} fields, the header has {}", origin, r + 1, fields.size(), width));
    for (std::size_t c = 0; c < width; ++c) {
      double v = kNaN;
      if (numeric[c] && parse_number(fields[c], v)) values[c].push_back(v);
      else numeric[c] = false;
    }
  }
  Curve curve;
  for (std::size_t c = 0; c < width; ++c) {
    if (!numeric[c]) continue;
    std::string name(header[c]);
    while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
    curve.columns.push_back(std::move(name));
    curve.values.push_back(std::move(values[c]));
  }
  return curve;
}

Curve read_curve_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(fmt::format("{}: cannot be read", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_curve_csv(text.str(), path.string());
}

std::vector<std::vector<double>> resample(const Curve& curve, const std::string& grid_column,
                                          const std::vector<double>& grid, const std::vector<std::string>& held) {
  const int g = curve.column(grid_column);
  if (g < 0) throw core::InputError(fmt::format("curve has no numeric column \"{}\" to resample on", grid_column));
  std::vector<std::vector<double>> out(curve.columns.size(), std::vector<double>(grid.size(), kNaN));
  if (curve.rows() == 0) return out;
  const auto& x = curve.values[static_cast<std::size_t>(g)];
  for (std::size_t c = 0; c < curve.columns.size(); ++c) {
    const bool step = static_cast<int>(c) != g && std::find(held.begin(), held.end(), curve.columns[c]) != held.end();
    for (std::size_t i = 0; i < grid.size(); ++i) out[c][i] = first_passage(x, curve.values[c], grid[i], step);
  }
  return out;
}

std::vector<std::string> stress_columns(const Curve& curve) {
  std::vector<std::string> out;
  for (const auto& name : curve.columns)
    if (name == "q_over_p" || name == "p_over_P" || name.rfind("sigma_", 0) == 0) out.push_back(name);
  return out;
}

std::vector<double> uniform_grid(double from, double to, double step) {
  if (!(step > 0.0) || !(to >= from) || !std::isfinite(from) || !std::isfinite(to))
    throw core::InputError(fmt::format("grid from {} to {} by {}: expected from <= to and a positive step", from, to, step));
  const double count = std::floor((to - from) / step + 1e-9);
  if (!(count <= 1e7)) throw core::InputError(fmt::format("grid from {} to {} by {}: too many points", from, to, step));
  const auto intervals = static_cast<long long>(count);
  std::vector<double> grid;
  for (long long i = 0; i <= intervals; ++i) grid.push_back(from + static_cast<double>(i) * step);
  return grid;
}

std::vector<double> grid_for(const std::vector<Curve>& curves, const GridChoice& choice) {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -std::numeric_limits<double>::infinity();
  for (const Curve& curve : curves) {
    const int g = curve.column(choice.column);
    if (g < 0) throw core::InputError(fmt::format("--grid {}: the curves have no numeric column of that name", choice.column));
    const auto& x = curve.values[static_cast<std::size_t>(g)];
    if (x.empty()) continue;
    lowest = std::min(lowest, x.front());
    for (double v : x) highest = std::max(highest, v);
  }
  const double from = std::isnan(choice.from) ? lowest : choice.from;
  const double to = std::isnan(choice.to) ? highest : choice.to;
  if (!std::isfinite(from) || !std::isfinite(to)) return {};
  if (to == from) return {from};
  return uniform_grid(from, to, choice.step > 0.0 ? choice.step : (to - from) / 200.0);
}

CurveStatistics curve_statistics(const std::vector<Curve>& curves, const std::string& grid_column,
                                 const std::vector<double>& grid, const std::vector<std::string>& held) {
  CurveStatistics s;
  s.grid_column = grid_column;
  s.grid = grid;
  if (!curves.empty())
    for (const auto& name : curves.front().columns)
      if (name != grid_column) s.columns.push_back(name);
  std::vector<std::vector<RunningStatistics>> acc(s.columns.size(), std::vector<RunningStatistics>(grid.size()));
  std::vector<RunningStatistics> reach(grid.size());
  for (const Curve& curve : curves) {
    const auto values = resample(curve, grid_column, grid, held);
    const auto& x = values[static_cast<std::size_t>(curve.column(grid_column))];
    for (std::size_t i = 0; i < grid.size(); ++i)
      if (!std::isnan(x[i])) reach[i].add(1.0);
    for (std::size_t c = 0; c < s.columns.size(); ++c) {
      const int k = curve.column(s.columns[c]);
      if (k < 0) continue;
      for (std::size_t i = 0; i < grid.size(); ++i)
        if (!std::isnan(values[static_cast<std::size_t>(k)][i])) acc[c][i].add(values[static_cast<std::size_t>(k)][i]);
    }
  }
  for (const auto& r : reach) s.count.push_back(r.count());
  s.mean.assign(s.columns.size(), std::vector<double>(grid.size()));
  s.std.assign(s.columns.size(), std::vector<double>(grid.size()));
  for (std::size_t c = 0; c < s.columns.size(); ++c)
    for (std::size_t i = 0; i < grid.size(); ++i) {
      s.mean[c][i] = acc[c][i].mean();
      s.std[c][i] = acc[c][i].standard_deviation();
    }
  return s;
}

std::string format_curve_statistics_csv(const CurveStatistics& s) {
  std::string out = s.grid_column + ",count";
  for (const auto& name : s.columns) out += fmt::format(",{}_mean,{}_std", name, name);
  out += '\n';
  for (std::size_t i = 0; i < s.grid.size(); ++i) {
    out += number(s.grid[i]) + fmt::format(",{}", s.count[i]);
    for (std::size_t c = 0; c < s.columns.size(); ++c) {
      out += ',';
      out += number(s.mean[c][i]);
      out += ',';
      out += number(s.std[c][i]);
    }
    out += '\n';
  }
  return out;
}

Fluctuations fluctuations(const std::vector<Curve>& curves, double eps_1_max, int intervals,
                          const std::vector<std::string>& held) {
  Fluctuations f;
  f.eps_1_max = eps_1_max;
  f.intervals = intervals;
  f.samples = static_cast<long long>(curves.size());
  if (!(eps_1_max > 0.0) || intervals < 1)
    throw core::InputError(fmt::format("fluctuations over 0 <= eps_1 <= {} on {} intervals: expected a positive range "
                                     "and at least one interval", eps_1_max, intervals));
  const auto grid = uniform_grid(0.0, eps_1_max, eps_1_max / intervals);
  for (const Curve& curve : curves)
    for (const char* name : {"q_over_p", "eps_v"})
      if (curve.column(name) < 0) throw core::InputError(fmt::format("fluctuations: a curve has no column \"{}\"", name));
  const auto s = curve_statistics(curves, "eps_1", grid, held);
  const auto q = static_cast<std::size_t>(std::find(s.columns.begin(), s.columns.end(), "q_over_p") - s.columns.begin());
  const auto v = static_cast<std::size_t>(std::find(s.columns.begin(), s.columns.end(), "eps_v") - s.columns.begin());
  RunningStatistics q_std, v_std, count;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (s.count[i] < 2 || std::isnan(s.std[q][i]) || std::isnan(s.std[v][i])) continue;
    q_std.add(s.std[q][i]);
    v_std.add(s.std[v][i]);
    count.add(static_cast<double>(s.count[i]));
    f.covered_eps_1 = grid[i];
  }
  f.points = static_cast<int>(q_std.count());
  f.std_q_over_p = q_std.mean();
  f.std_eps_v = v_std.mean();
  f.min_count = f.points > 0 ? static_cast<long long>(count.min()) : 0;
  f.max_count = f.points > 0 ? static_cast<long long>(count.max()) : 0;
  return f;
}

}  // namespace staircase::study
