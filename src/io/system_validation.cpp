#include "staircase/io/system_validation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"

namespace staircase::io {
namespace {

const char* const kAxis[] = {"x", "y", "z"};

}  // namespace

template <int D>
void validate_system(const state::System<D>& s, const std::string& source) {
  try {
    s.cell.validate();
  } catch (const std::invalid_argument& e) {
    throw core::InputError(fmt::format("{}: {}", source, e.what()));
  }
  const auto& p = s.particles;
  const auto grain = [&](std::size_t k) { return fmt::format("grain id {} (row {})", p.id[k], k + 1); };
  if (p.size() < 2) throw core::InputError(fmt::format("{}: {} grains: a sample needs at least 2", source, p.size()));
  {
    // Ids name the grains in every message and output: each once (a LAMMPS file refuses repeats too).
    std::vector<std::pair<std::int64_t, std::size_t>> ids(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) ids[k] = {p.id[k], k};
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 1; k < ids.size(); ++k)
      if (ids[k].first == ids[k - 1].first)
        throw core::InputError(fmt::format("{}: grain id {} appears twice (rows {} and {}): expected each id once", source,
                                     ids[k].first, ids[k - 1].second + 1, ids[k].second + 1));
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!(std::isfinite(p.radius[k]) && p.radius[k] > 0.0))
      throw core::InputError(fmt::format("{}: {} has radius {}: expected a positive finite length", source, grain(k), p.radius[k]));
    if (!(std::isfinite(p.mass[k]) && p.mass[k] > 0.0))
      throw core::InputError(fmt::format("{}: {} has mass {}: expected a positive finite mass", source, grain(k), p.mass[k]));
    for (int a = 0; a < D; ++a) {
      if (!std::isfinite(p.x[a][k]))
        throw core::InputError(fmt::format("{}: {} has {} = {}: expected a finite coordinate", source, grain(k), kAxis[a], p.x[a][k]));
      if (!std::isfinite(p.v[a][k]))
        throw core::InputError(fmt::format("{}: {} has v{} = {}: expected a finite velocity", source, grain(k), kAxis[a], p.v[a][k]));
    }
    for (const auto& w : p.w)
      if (!std::isfinite(w[k]))
        throw core::InputError(fmt::format("{}: {} has angular velocity {}: expected a finite number", source, grain(k), w[k]));
  }
  const double diameter = 2.0 * p.largest_radius();
  for (int a = 0; a < D; ++a) {
    if (!s.cell.walled(a)) continue;
    const double length = s.cell.h(a, a);
    if (p.size() > 0 && !(length > diameter))
      throw core::InputError(fmt::format("{}: the walls along axis {} are {} apart, not more than the largest grain diameter {}: "
                                   "opposite walls would overlap the same grain",
                                   source, kAxis[a], length, diameter));
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double x = p.x[a][k];
      if (!(x > 0.0 && x < length))
        throw core::InputError(fmt::format("{}: {} has {} = {}, outside the walls at {} = 0 and {} = {}: expected its centre "
                                     "strictly between them (a grain may overlap a wall by less than its radius {})",
                                     source, grain(k), kAxis[a], x, kAxis[a], kAxis[a], length, p.radius[k]));
    }
  }
  if (s.cell.any_periodic() && p.size() > 0) {
    const double cutoff = diameter + s.neighbors.skin;
    const Mat<D> h_inv = s.cell.h.inverse();
    for (int a = 0; a < D; ++a) {
      if (!s.cell.periodic(a)) continue;
      const double width = 1.0 / h_inv.row(a).norm();
      if (width < 2.0 * cutoff)
        throw core::InputError(fmt::format("{}: the periodic cell is {} wide along axis {}, less than twice the neighbour cutoff "
                                     "(largest diameter {} + skin {}): a grain would meet its own image; expected a "
                                     "larger cell or a smaller integration.skin",
                                     source, width, kAxis[a], diameter, s.neighbors.skin));
    }
  }
}

template void validate_system<2>(const state::System<2>&, const std::string&);
template void validate_system<3>(const state::System<3>&, const std::string&);

}  // namespace staircase::io
