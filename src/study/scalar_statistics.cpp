#include "staircase/study/scalar_statistics.hpp"

#include <cmath>

#include <fmt/format.h>

namespace staircase::study {
namespace {

void flatten(const nlohmann::json& value, const std::string& key, std::map<std::string, double>& out) {
  if (value.is_boolean()) {
    out[key] = value.get<bool>() ? 1.0 : 0.0;
  } else if (value.is_number()) {
    out[key] = value.get<double>();
  } else if (value.is_object()) {
    for (const auto& [name, inner] : value.items()) flatten(inner, key.empty() ? name : key + "." + name, out);
  } else if (value.is_array()) {
    // Arrays of numbers or of arrays of numbers (vectors, tensors); an array holding objects is a
    // history (min_eigenvalue_history) of varying length, not a scalar result.
    for (const auto& inner : value)
      if (inner.is_object() || inner.is_string()) return;
    for (std::size_t i = 0; i < value.size(); ++i) flatten(value[i], fmt::format("{}.{}", key, i), out);
  }
}

std::string number(double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{:.10g}", x); }
nlohmann::json json_number(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }

}  // namespace

std::map<std::string, double> flatten_numbers(const nlohmann::json& summary) {
  std::map<std::string, double> out;
  flatten(summary, "", out);
  return out;
}

ScalarStatistics scalar_statistics(const std::vector<std::map<std::string, double>>& samples) {
  ScalarStatistics s;
  s.samples = static_cast<long long>(samples.size());
  for (const auto& sample : samples)
    for (const auto& [key, value] : sample)
      if (std::isfinite(value)) s.keys[key].add(value);
  return s;
}

std::string format_scalars_csv(const ScalarStatistics& s) {
  std::string out = "key,count,mean,std,min,max\n";
  for (const auto& [key, r] : s.keys)
    out += fmt::format("{},{},{},{},{},{}\n", key, r.count(), number(r.mean()), number(r.standard_deviation()),
                       number(r.min()), number(r.max()));
  return out;
}

nlohmann::json scalars_json(const ScalarStatistics& s) {
  nlohmann::json keys = nlohmann::json::object();
  for (const auto& [key, r] : s.keys)
    keys[key] = {{"count", r.count()}, {"mean", json_number(r.mean())}, {"std", json_number(r.standard_deviation())},
                 {"min", json_number(r.min())}, {"max", json_number(r.max())}};
  return {{"samples", s.samples}, {"keys", keys}};
}

}  // namespace staircase::study
