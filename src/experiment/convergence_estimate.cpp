#include "staircase/experiment/convergence_estimate.hpp"

#include <cmath>

namespace staircase::experiment {

void ConvergenceEstimate::restart(const std::string& stage) {
  stage_ = stage;
  started_ = false;
  seconds_left_.reset();
}

void ConvergenceEstimate::add(const std::string& stage, long long steps, double seconds, double residual) {
  if (stage != stage_ || !started_) {
    restart(stage);
    started_ = true;
    first_steps_ = steps;
    first_seconds_ = seconds;
    first_log_ = std::log(std::max(residual, 1.0));
    return;
  }
  const double now_log = std::log(std::max(residual, 1.0));
  const double decayed = first_log_ - now_log;
  if (steps <= first_steps_ || !(decayed > 0.0)) {
    seconds_left_.reset();
    return;
  }
  const double seconds_per_step = (seconds - first_seconds_) / static_cast<double>(steps - first_steps_);
  const double steps_per_unit_log = static_cast<double>(steps - first_steps_) / decayed;
  seconds_left_ = now_log * steps_per_unit_log * seconds_per_step;
}

}  // namespace staircase::experiment
