// `staircase displacements FROM TO --out DIR`: the displacement field between two saved states of
// the same grains (e.g. the prepared.sample and final.sample of a test): DIR/displacements.vtp
// (grains of TO with displacement and non_affine_displacement), DIR/correlation.csv (r, C(r),
// pairs) and DIR/summary.json (correlation_length, ...). See analysis/displacement_field.hpp.
#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "staircase/analysis/displacement_field.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/io/displacement_vtk.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::cli {
namespace {

template <int D>
int displacements(const DisplacementArgs& args) {
  const auto from = io::load_sample<D>(args.from);
  const auto to = io::load_sample<D>(args.to);
  analysis::DisplacementField<D> field;
  try {
    field = analysis::displacement_field(from, to);
  } catch (const std::invalid_argument& e) {
    throw core::InputError(fmt::format("{} and {}: {}", args.from, args.to, e.what()));
  }
  double diameter = 0.0;
  for (double r : to.particles.radius) diameter += 2.0 * r;
  diameter /= static_cast<double>(std::max<std::size_t>(to.particles.size(), 1));
  double half_cell = to.cell.h(0, 0);
  for (int a = 0; a < D; ++a) half_cell = std::min(half_cell, to.cell.h(a, a));
  half_cell *= 0.5;
  const double dr = args.bin_width > 0.0 ? args.bin_width : 0.5 * diameter;
  const double r_max = args.max_distance > 0.0 ? args.max_distance : half_cell;
  if (!(r_max > dr))
    throw core::InputError(fmt::format("--bin {} must be below --max-r {}", dr, r_max));
  const auto c = analysis::vector_correlation(to, field.non_affine, dr, r_max);

  const std::filesystem::path out = args.out;
  std::filesystem::create_directories(out);
  io::write_displacements_vtp(out / "displacements.vtp", to, field);
  std::string csv = "r,correlation,pairs\n";
  for (std::size_t b = 0; b < c.r.size(); ++b) csv += fmt::format("{:.10g},{:.10g},{}\n", c.r[b], c.value[b], c.pairs[b]);
  io::write_file_atomically(out / "correlation.csv", csv);
  nlohmann::json summary;
  summary["from"] = args.from;
  summary["to"] = args.to;
  summary["grains"] = to.particles.size();
  summary["mean_diameter"] = diameter;
  summary["bin_width"] = dr;
  summary["max_distance"] = r_max;
  summary["correlation_length"] = c.length;
  summary["correlation_length_over_d"] = c.length / diameter;
  summary["correlation_length_1e"] = c.length_1e;
  summary["rms_non_affine"] = field.rms_non_affine;
  summary["rms_affine"] = field.rms_affine;
  nlohmann::json f = nlohmann::json::array();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) f.push_back(field.deformation(a, b));
  summary["deformation_gradient"] = f;
  io::write_json_file(out / "summary.json", summary);
  fmt::print("staircase: displacements in {} (correlation length {:.4g}, {:.3g} d)\n", out.string(), c.length,
             c.length / diameter);
  return 0;
}

}  // namespace

int displacements_command(const DisplacementArgs& args) {
  for (const auto& path : {args.from, args.to})
    if (!std::filesystem::exists(path)) throw core::InputError(fmt::format("{}: no such sample file", path));
  const int d = io::sample_dimension(args.from);
  if (io::sample_dimension(args.to) != d)
    throw core::InputError(fmt::format("{} is {}D and {} is not", args.from, d, args.to));
  return d == 2 ? displacements<2>(args) : displacements<3>(args);
}

}  // namespace staircase::cli
