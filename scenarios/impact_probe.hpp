#pragma once
// Runs a single impact (two grains, or a grain and a wall) until the contact has opened again, and
// records what the closed forms of docs/validation.md 1 are about: the contact duration (first and last instants
// of positive overlap, each interpolated linearly between the two steps that bracket it), the largest
// overlap and the largest normal force. The caller supplies the overlap as a function of the state,
// and may observe every step (for instance to follow the sliding flag of the contact).
#include <algorithm>
#include <cstdint>
#include <functional>
#include <stdexcept>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/state/system.hpp"

namespace staircase::scenarios {

struct ImpactRecord {
  double contact_start = 0.0;     // [time]
  double contact_end = 0.0;       // [time]
  double max_overlap = 0.0;       // [length]
  double max_normal_force = 0.0;  // [force], over every grain and wall contact
  std::int64_t contact_steps = 0; // steps that ended with a positive overlap
  double duration() const { return contact_end - contact_start; }
};

template <int D>
ImpactRecord run_impact(state::System<D>& s, const std::function<double(const state::System<D>&)>& overlap,
                        std::int64_t max_steps,
                        const std::function<void(const state::System<D>&, double)>& on_contact_step = {}) {
  dynamics::prepare(s);
  ImpactRecord r;
  double previous = overlap(s);
  if (previous > 0.0) throw std::invalid_argument("run_impact: the grains must start apart");
  bool started = false;
  for (std::int64_t k = 0; k < max_steps; ++k) {
    const double t_before = s.time;
    dynamics::step(s);
    const double h = overlap(s);
    const double dt = s.time - t_before;
    if (!started && h > 0.0) {
      started = true;
      r.contact_start = t_before + dt * (-previous) / (h - previous);
    }
    if (started) {
      if (h <= 0.0) {
        r.contact_end = t_before + dt * previous / (previous - h);
        return r;
      }
      ++r.contact_steps;
      r.max_overlap = std::max(r.max_overlap, h);
      for (double f : s.pairs.history.normal_force) r.max_normal_force = std::max(r.max_normal_force, f);
      for (double f : s.wall_contacts.history.normal_force) r.max_normal_force = std::max(r.max_normal_force, f);
      if (on_contact_step) on_contact_step(s, h);
    }
    previous = h;
  }
  throw std::runtime_error("run_impact: the contact did not open again within max_steps");
}

}  // namespace staircase::scenarios
