#pragma once
// The static tests' definitions from the experiment keys of [test], in the units of the sample
// (loads given over P times P): the SEM path (sem::SemDef) and the limit analysis (yield).
#include <vector>

#include "staircase/io/config.hpp"
#include "staircase/limit/limit_analysis.hpp"
#include "staircase/sem/path_following.hpp"

namespace staircase::experiment {

// unload_at: the reversal points of test.unload_at, over P (unload_points.hpp).
sem::SemDef sem_definition(const io::Config& config, double pressure, const std::vector<double>& unload_at);

struct YieldDef {
  limit::LimitDef limit;     // test.pyramid_faces (3D)
  bool kinematic_check = false;  // test.limit_check: the dual (kinematic) LP on the same network too
};

YieldDef yield_definition(const io::Config& config, double pressure);

}  // namespace staircase::experiment
