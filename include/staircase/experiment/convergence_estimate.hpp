#pragma once
// Estimate of the time left before a relaxation reaches its tolerance, for the progress line.
// Relaxation towards equilibrium is roughly exponential in the number of steps, with bursts when the
// packing rearranges: the estimate fits the decay of log(residual / tolerance) since the stage
// began (residual = the worst of the force, torque and stress errors, each over its tolerance)
// and extrapolates it. Until the residual has decayed at all it says nothing.
#include <optional>
#include <string>

namespace staircase::experiment {

class ConvergenceEstimate {
 public:
  // A new stage (its residual history restarts).
  void restart(const std::string& stage);
  // One check: the step count, the wall time so far [s], and the residual in units of the tolerance.
  void add(const std::string& stage, long long steps, double seconds, double residual_over_tolerance);
  // Seconds left, when an estimate exists.
  std::optional<double> seconds_left() const { return seconds_left_; }

 private:
  std::string stage_;
  bool started_ = false;
  long long first_steps_ = 0;
  double first_seconds_ = 0.0;
  double first_log_ = 0.0;
  std::optional<double> seconds_left_;
};

}  // namespace staircase::experiment
