// `staircase scaling DIR... --out FILE`: the decay with N of the sample-to-sample fluctuations of
// several ensembles (their statistics/fluctuations.json), fitted by a power law (docs/studies.md, study 3).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/study/power_law_fit.hpp"

namespace staircase::cli {
namespace {

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json fit_json(const std::vector<double>& n, const std::vector<double>& y) {
  const auto fit = study::fit_power_law(n, y);
  return {{"exponent", number(fit.exponent)}, {"exponent_error", number(fit.exponent_error)},
          {"prefactor", number(fit.prefactor)}, {"points", fit.points}, {"residual_rms", number(fit.residual_rms)}};
}

}  // namespace

int scaling_command(const ScalingArgs& args) {
  std::vector<double> n, q, v;
  nlohmann::json points = nlohmann::json::array();
  for (const auto& dir : args.dirs) {
    const auto path = std::filesystem::path(dir) / "statistics" / "fluctuations.json";
    std::ifstream in(path, std::ios::binary);
    if (!in) throw core::InputError(fmt::format("{}: no {} (run `staircase ensemble` or `staircase statistics` on it first)",
                                              dir, path.string()));
    std::ostringstream text;
    text << in.rdbuf();
    nlohmann::json f;
    try {
      f = nlohmann::json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
      throw core::InputError(fmt::format("{}: not readable: {}", path.string(), e.what()));
    }
    if (!f.value("n", nlohmann::json()).is_number() || !f.value("std_q_over_p", nlohmann::json()).is_number() ||
        !f.value("std_eps_v", nlohmann::json()).is_number())
      throw core::InputError(fmt::format("{}: no n, std_q_over_p or std_eps_v (fewer than two samples reach eps_1 > 0?)",
                                       path.string()));
    n.push_back(f["n"].get<double>());
    q.push_back(f["std_q_over_p"].get<double>());
    v.push_back(f["std_eps_v"].get<double>());
    points.push_back({{"dir", dir}, {"n", n.back()}, {"samples", f.value("samples", 0)}, {"std_q_over_p", q.back()},
                      {"std_eps_v", v.back()}, {"eps_1_max", f.value("eps_1_max", 0.0)},
                      {"covered_eps_1", f.value("covered_eps_1", 0.0)},
                      {"interpolation", f.value("interpolation", std::string("linear"))}});
  }
  const nlohmann::json result = {{"model", "std = prefactor * n^exponent, least squares on log std against log n"},
                                 {"points", points},
                                 {"q_over_p", fit_json(n, q)},
                                 {"eps_v", fit_json(n, v)}};
  io::write_json_file(args.out, result);
  std::printf("staircase: std(q/P) ~ N^%.3f +- %.3f, std(eps_v) ~ N^%.3f +- %.3f over %zu ensembles; in %s\n",
              result["q_over_p"]["exponent"].get<double>(),
              result["q_over_p"]["exponent_error"].is_null() ? NAN : result["q_over_p"]["exponent_error"].get<double>(),
              result["eps_v"]["exponent"].get<double>(),
              result["eps_v"]["exponent_error"].is_null() ? NAN : result["eps_v"]["exponent_error"].get<double>(),
              n.size(), args.out.c_str());
  return 0;
}

}  // namespace staircase::cli
