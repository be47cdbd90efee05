#pragma once
// Statistics over samples of the scalar results of their summary.json (q1_over_p, phi, z_star,
// moduli, ...): every number of the summary, nested objects and arrays of numbers flattened with
// dots (`preparation.phi`, `strain.1`, `stiffness_tensor.0.1`), booleans as 0 or 1 (the mean of
// `q1_reached` is the fraction of samples that reached q1); strings and arrays of objects are left
// out.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "staircase/study/running_statistics.hpp"

namespace staircase::study {

std::map<std::string, double> flatten_numbers(const nlohmann::json& summary);

struct ScalarStatistics {
  long long samples = 0;
  std::map<std::string, RunningStatistics> keys;  // sorted by key
};
ScalarStatistics scalar_statistics(const std::vector<std::map<std::string, double>>& samples);

// CSV `key,count,mean,std,min,max`, one row per key; NaN as `nan`.
std::string format_scalars_csv(const ScalarStatistics& statistics);
// {"samples": n, "keys": {"phi": {"count", "mean", "std", "min", "max"}, ...}}, NaN as null.
nlohmann::json scalars_json(const ScalarStatistics& statistics);

}  // namespace staircase::study
