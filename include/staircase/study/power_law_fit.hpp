#pragma once
// y = A x^b fitted by least squares on log y = log A + b log x, for the decay of the sample-to-sample
// fluctuations with the number of grains N (docs/studies.md, study 3; b = -1/2 for independent regions).
#include <vector>

namespace staircase::study {

struct PowerLawFit {
  int points = 0;
  double exponent = 0.0;        // b
  double exponent_error = 0.0;  // standard error of b: sqrt(s^2 / Sxx), s^2 = sum r^2 / (m - 2); NaN for m = 2
  double prefactor = 0.0;       // A
  double residual_rms = 0.0;    // sqrt(sum r^2 / m) of the residuals of log y
};

// Throws core::InputError for fewer than two points, non-positive values or a single distinct x.
PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace staircase::study
