#pragma once
// Coordination, rattlers and sliding contacts (theory 8.3, 8.4). A contact carries force when its normal
// force exceeds force_tolerance times the mean normal force of the touching contacts. A grain-wall
// contact counts once, for its grain: z = (2 N_gg + N_gw) / N. Rattlers are removed again and again
// until none is left: a grain is a rattler when fewer than 2 force-carrying contacts remain
// (frictional grains), or fewer than d + 1 (frictionless). z* is the coordination of the rest, and
// z = (1 - x0) z* with x0 the rattler fraction: rattlers carry no force, so z, like z*, counts only
// the contacts between non-rattlers (and their wall contacts); grain_contacts and wall_contacts count
// every contact above the tolerance.
#include <cstddef>
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::analysis {

struct Coordination {
  double z = 0.0;
  double z_star = 0.0;
  double rattler_fraction = 0.0;
  std::size_t grain_contacts = 0;  // force-carrying grain-grain contacts
  std::size_t wall_contacts = 0;   // force-carrying grain-wall contacts
  std::size_t sliding_contacts = 0;
  double sliding_fraction = 0.0;   // sliding / force-carrying grain-grain contacts (0 when frictionless)
  std::vector<bool> rattler;
  std::vector<int> contacts;       // per grain: force-carrying contacts counted in z (0 for rattlers)
};

inline constexpr double kDefaultForceTolerance = 1e-9;

// The normal force below which a contact counts as carrying none: force_tolerance times the mean
// normal force of the touching contacts (grain pairs and walls); 0 without any.
template <int D>
double force_threshold(const state::System<D>& system, double force_tolerance = kDefaultForceTolerance);

template <int D>
Coordination coordination(const state::System<D>& system, double force_tolerance = kDefaultForceTolerance);

// Solid fraction: grain volume (area in 2D) over cell volume.
template <int D>
double solid_fraction(const state::System<D>& system);

}  // namespace staircase::analysis
