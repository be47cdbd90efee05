#include "staircase/study/power_law_fit.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"

namespace staircase::study {

PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2)
    throw core::InputError(fmt::format("power-law fit: {} x and {} y values, expected at least two pairs", x.size(), y.size()));
  const std::size_t m = x.size();
  double mean_x = 0.0, mean_y = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0))
      throw core::InputError(fmt::format("power-law fit: point {} is ({}, {}), expected positive values", i, x[i], y[i]));
    mean_x += std::log(x[i]);
    mean_y += std::log(y[i]);
  }
  mean_x /= static_cast<double>(m);
  mean_y /= static_cast<double>(m);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double dx = std::log(x[i]) - mean_x;
    sxx += dx * dx;
    sxy += dx * (std::log(y[i]) - mean_y);
  }
  if (!(sxx > 0.0)) throw core::InputError("power-law fit: every point has the same x (one N), the exponent is undefined");
  PowerLawFit fit;
  fit.points = static_cast<int>(m);
  fit.exponent = sxy / sxx;
  const double intercept = mean_y - fit.exponent * mean_x;
  fit.prefactor = std::exp(intercept);
  double ssr = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double r = std::log(y[i]) - intercept - fit.exponent * std::log(x[i]);
    ssr += r * r;
  }
  fit.residual_rms = std::sqrt(ssr / static_cast<double>(m));
  fit.exponent_error = m > 2 ? std::sqrt(ssr / static_cast<double>(m - 2) / sxx) : std::numeric_limits<double>::quiet_NaN();
  return fit;
}

}  // namespace staircase::study
