#pragma once
// A granular gas in a periodic cube (square in 2D): grains placed at random without overlap at a
// given solid fraction, diameters uniform in [diameter_min, diameter_max], random velocities with zero
// total momentum scaled to a given rms speed. Random sequential placement, overlaps checked on a grid
// of bins; it jams above a solid fraction of about 0.3 in 3D (0.45 in 2D), so it is meant for the
// dilute gases that preparation protocols start from. Deterministic for a given seed
// (std::mt19937_64, with the uniform draws done by hand so that every standard library gives the
// same gas).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::scenarios {

struct RandomGasDef {
  int grains = 200;
  double diameter_min = 1.0;    // [length]
  double diameter_max = 1.0;    // [length]
  double solid_fraction = 0.2;
  double density = 1.0;         // [mass/length^d]
  double rms_speed = 1.0;       // sqrt(<|v|^2>) [length/time]
  double skin = 0.0;            // [length]; 0: 10% of diameter_max
  std::uint64_t seed = 1;
  int max_attempts_per_grain = 10000;
};

namespace detail {
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
}  // namespace detail

template <int D>
state::System<D> random_gas_periodic(const RandomGasDef& def, const contact::ContactModel& model) {
  if (def.grains < 1) throw std::invalid_argument("random_gas_periodic: grains must be >= 1");
  if (!(def.solid_fraction > 0.0 && def.solid_fraction < 0.5))
    throw std::invalid_argument("random_gas_periodic: solid_fraction must lie in (0, 0.5)");
  std::mt19937_64 rng(def.seed);
  std::vector<double> radii(static_cast<std::size_t>(def.grains));
  double volume = 0.0;
  for (auto& r : radii) {
    r = 0.5 * (def.diameter_min + (def.diameter_max - def.diameter_min) * detail::uniform01(rng));
    volume += geometry::Particles<D>::grain_volume(r);
  }
  const double size = std::pow(volume / def.solid_fraction, 1.0 / D);
  state::System<D> s;
  s.cell.h = Mat<D>::Identity() * size;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  // Placement: a grid of bins at least one largest diameter wide, so that a trial position is
  // checked against the grains of the 3^d bins around it only.
  const double reach_max = def.diameter_max;
  const int bins = std::max(1, static_cast<int>(size / reach_max));
  const double bin_width = size / bins;
  std::size_t total_bins = 1;
  for (int a = 0; a < D; ++a) total_bins *= static_cast<std::size_t>(bins);
  std::vector<std::vector<std::uint32_t>> members(total_bins);
  auto bin_index = [&](const std::array<int, D>& b) {
    std::size_t flat = 0;
    for (int a = D - 1; a >= 0; --a) flat = flat * static_cast<std::size_t>(bins) + static_cast<std::size_t>(b[a]);
    return flat;
  };
  for (double r : radii) {
    bool placed = false;
    for (int attempt = 0; attempt < def.max_attempts_per_grain && !placed; ++attempt) {
      Vec<D> x;
      std::array<int, D> home{};
      for (int a = 0; a < D; ++a) {
        x[a] = size * detail::uniform01(rng);
        home[a] = std::min(bins - 1, static_cast<int>(x[a] / bin_width));
      }
      placed = true;
      // Visit the 3^d neighbouring bins (fewer when there are fewer than 3 bins along an axis).
      const int span = std::min(bins, 3);
      std::array<int, D> offset{};
      for (bool more = true; more && placed;) {
        std::array<int, D> b{};
        for (int a = 0; a < D; ++a) b[a] = ((home[a] + offset[a] - (span > 1 ? 1 : 0)) % bins + bins) % bins;
        for (std::uint32_t k : members[bin_index(b)]) {
          Vec<D> d = x - s.particles.position(k);
          for (int a = 0; a < D; ++a) d[a] -= size * std::round(d[a] / size);
          const double reach = r + s.particles.radius[k];
          if (d.squaredNorm() < reach * reach) {
            placed = false;
            break;
          }
        }
        int a = 0;
        while (a < D && ++offset[a] == span) offset[a++] = 0;
        more = a < D;
      }
      if (placed) {
        members[bin_index(home)].push_back(static_cast<std::uint32_t>(s.particles.size()));
        s.particles.add(x, r, def.density);
      }
    }
    if (!placed)
      throw std::runtime_error("random_gas_periodic: could not place grain " + std::to_string(s.particles.size()) +
                               " without overlap; lower solid_fraction");
  }
  // Velocities: uniform components, momentum removed, scaled to the rms speed.
  const std::size_t n = s.particles.size();
  Vec<D> momentum = Vec<D>::Zero();
  double mass = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    Vec<D> v;
    for (int a = 0; a < D; ++a) v[a] = 2.0 * detail::uniform01(rng) - 1.0;
    s.particles.set_velocity(k, v);
    momentum += s.particles.mass[k] * v;
    mass += s.particles.mass[k];
  }
  double sum2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec<D> v = s.particles.velocity(k) - momentum / mass;
    s.particles.set_velocity(k, v);
    sum2 += v.squaredNorm();
  }
  const double scale = sum2 > 0.0 ? def.rms_speed / std::sqrt(sum2 / static_cast<double>(n)) : 0.0;
  for (std::size_t k = 0; k < n; ++k) s.particles.set_velocity(k, scale * s.particles.velocity(k));
  s.contact = model;
  s.neighbors.skin = def.skin > 0.0 ? def.skin : 0.1 * def.diameter_max;
  return s;
}

}  // namespace staircase::scenarios
