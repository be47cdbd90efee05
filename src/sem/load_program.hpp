#pragma once
// The legs of a SEM path's load program (test.unload_at, test.unload_by): up to each reversal
// point and back down by unload_by, then on to max_q. Shared by the 2D and 3D paths.
#include <algorithm>
#include <vector>

#include "staircase/sem/path_following.hpp"

namespace staircase::sem::detail {

// One leg of the load program: from the current q to target, loading (q rising) or unloading.
struct Leg {
  double target;
  bool unloading;
};

inline std::vector<Leg> load_program(const SemDef& def) {
  std::vector<Leg> legs;
  for (double at : def.unload_at) {
    if (at >= def.max_q) break;
    legs.push_back({at, false});
    legs.push_back({std::max(0.0, at - def.unload_by), true});
  }
  legs.push_back({def.max_q, false});
  return legs;
}

}  // namespace staircase::sem::detail
