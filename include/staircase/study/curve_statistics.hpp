#pragma once
// Sample-to-sample statistics of the curves of an ensemble (docs/studies.md study 3, the macroscopic limit): each
// sample's curve.csv is resampled on a common grid of one of its columns (eps_1, or q_over_p for a
// stress-controlled test) by linear interpolation, then every numeric column gets its mean, sample
// standard deviation and count at each grid point.
//
// The value of a curve at a grid point g is interpolated on the first pair of consecutive rows whose
// values of the grid column bracket g: the first time the test passes g. So a curve need not be
// monotone in the grid column (unloading branches, tiny creep back of eps_1): a grid point reached
// again on a reloading branch keeps the value of the first passage, and a point beyond the curve's
// reach has none (the sample does not count there).
//
// Stress-controlled curves (biaxial_sic): a row is an equilibrium state, reached at the load of that
// row while the strain moved from the previous state to this one at that load. On a strain grid the
// load columns of such a curve (held columns) are read as that staircase: between two rows they take
// the later row's value (a grid point exactly on a row takes that row's), and the other columns
// (eps_v, ...) are interpolated linearly as before; on a grid of q_over_p nothing changes.
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace staircase::study {

// The numeric columns of a curve.csv (a column with any non-numeric value, like `stage`, is left
// out). values[c][r] is row r of column c.
struct Curve {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  int column(std::string_view name) const;  // -1 if absent
};

// Throws core::InputError (naming origin and the line) on a row with the wrong number of fields.
Curve parse_curve_csv(std::string_view text, const std::string& origin);
Curve read_curve_csv(const std::filesystem::path& path);

// Every column of `curve` at each grid value of column `grid_column` (NaN where the curve does not
// reach it). result[c][i] for column c of curve.columns and grid point i. Throws core::InputError if
// the curve has no such column.
// held: columns read as a staircase (the later row's value between two rows), see above.
std::vector<std::vector<double>> resample(const Curve& curve, const std::string& grid_column,
                                          const std::vector<double>& grid, const std::vector<std::string>& held = {});

// The load columns of a stress-controlled curve that `curve` has: q_over_p, p_over_P and the
// sigma_* columns.
std::vector<std::string> stress_columns(const Curve& curve);

// from, from + step, ... up to `to` (included within a rounding of 1e-9 step).
std::vector<double> uniform_grid(double from, double to, double step);

// The grid a set of curves gets unless told otherwise: NaN `from` means the smallest first value of
// the column over the curves, NaN `to` the largest value reached, step <= 0 means (to - from) / 200.
struct GridChoice {
  std::string column = "eps_1";
  double from = std::numeric_limits<double>::quiet_NaN();
  double to = std::numeric_limits<double>::quiet_NaN();
  double step = 0.0;
};
std::vector<double> grid_for(const std::vector<Curve>& curves, const GridChoice& choice);

struct CurveStatistics {
  std::string grid_column;
  std::vector<double> grid;
  std::vector<std::string> columns;        // the numeric columns of the first curve, but the grid column
  std::vector<long long> count;            // samples reaching each grid point
  std::vector<std::vector<double>> mean;   // mean[c][i]
  std::vector<std::vector<double>> std;    // sample standard deviation (n - 1), NaN for count < 2
};
CurveStatistics curve_statistics(const std::vector<Curve>& curves, const std::string& grid_column,
                                 const std::vector<double>& grid, const std::vector<std::string>& held = {});
// CSV: the grid column, `count`, then `<column>_mean`, `<column>_std` for each column; NaN as `nan`.
std::string format_curve_statistics_csv(const CurveStatistics& statistics);

// The sample-to-sample standard deviation of q/P and of eps_v, averaged over the grid points of
// 0 <= eps_1 <= eps_1_max (step eps_1_max / intervals) that at least two samples reach (docs/studies.md, study 3).
struct Fluctuations {
  double eps_1_max = 0.02;
  int intervals = 200;
  long long samples = 0;       // curves given
  int points = 0;              // grid points averaged over (count >= 2)
  long long min_count = 0;     // fewest and most samples at those points
  long long max_count = 0;
  double covered_eps_1 = 0.0;  // the largest eps_1 of those points
  double std_q_over_p = 0.0;
  double std_eps_v = 0.0;
};
// held: as for resample (the stress columns of stress-controlled curves).
Fluctuations fluctuations(const std::vector<Curve>& curves, double eps_1_max = 0.02, int intervals = 200,
                          const std::vector<std::string>& held = {});

}  // namespace staircase::study
