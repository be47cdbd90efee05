#include "staircase/prep/random_gas.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "staircase/core/errors.hpp"
#include "staircase/prep/unit_random.hpp"

namespace staircase::prep {
template <int D>
void place_random_gas(const GasDef& def, state::System<D>& s) {
  if (def.grains < 2) throw core::InputError(fmt::format("sample.n = {}: a sample needs at least 2 grains", def.grains));
  std::mt19937_64 rng(def.seed);
  std::vector<double> diameters(def.grains);
  double volume = 0.0;
  for (auto& d : diameters) {
    d = def.largest_diameter * (def.diameter_ratio + (1.0 - def.diameter_ratio) * unit_random(rng));
    volume += geometry::Particles<D>::grain_volume(0.5 * d);
  }
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  const double side = std::pow(volume / def.solid_fraction, 1.0 / D);
  const double a = def.largest_diameter;
  if (side < 3.0 * a)
    throw core::InputError(fmt::format("sample.n = {}: too few grains for a cell of at least three diameters", def.grains));

  s.particles = geometry::Particles<D>{};
  s.cell.h = Mat<D>::Identity() * side;
  s.cell.h_dot.setZero();
  s.cell.h_start = s.cell.h;
  for (int k = 0; k < D; ++k)
    s.cell.boundary[k] = def.periodic ? geometry::AxisBoundary::periodic : geometry::AxisBoundary::walls;

  // Background grid of bins of one largest diameter for the overlap test.
  const int bins = std::max(1, static_cast<int>(side / a));
  const double bin = side / bins;
  std::size_t total = 1;
  for (int k = 0; k < D; ++k) total *= static_cast<std::size_t>(bins);
  std::vector<std::vector<std::uint32_t>> grid(total);
  auto bin_index = [&](const Vec<D>& x, std::array<int, D>& b) {
    for (int k = 0; k < D; ++k) b[k] = std::clamp(static_cast<int>(x[k] / bin), 0, bins - 1);
  };
  auto flat = [&](const std::array<int, D>& b) {
    std::size_t f = 0;
    for (int k = D - 1; k >= 0; --k) f = f * static_cast<std::size_t>(bins) + static_cast<std::size_t>(b[k]);
    return f;
  };
  const std::size_t attempts_per_grain = 20000;
  for (double d : diameters) {
    const double r = 0.5 * d;
    bool placed = false;
    for (std::size_t attempt = 0; attempt < attempts_per_grain && !placed; ++attempt) {
      Vec<D> x;
      for (int k = 0; k < D; ++k)
        x[k] = def.periodic ? side * unit_random(rng) : r + (side - 2.0 * r) * unit_random(rng);
      std::array<int, D> b{};
      bin_index(x, b);
      bool free = true;
      std::array<int, D> off{};
      off.fill(-1);
      while (free) {
        std::array<int, D> nb{};
        bool inside = true;
        Vec<D> shift = Vec<D>::Zero();
        for (int k = 0; k < D; ++k) {
          nb[k] = b[k] + off[k];
          if (nb[k] < 0 || nb[k] >= bins) {
            if (!def.periodic) inside = false;
            shift[k] = nb[k] < 0 ? -side : side;
            nb[k] = (nb[k] + bins) % bins;
          }
        }
        if (inside)
          for (std::uint32_t other : grid[flat(nb)]) {
            const Vec<D> dx = s.particles.position(other) + shift - x;
            const double reach = r + s.particles.radius[other];
            // Periodic cells with few bins see a grain through several images: test the nearest one.
            Vec<D> nearest = dx;
            if (def.periodic)
              for (int k = 0; k < D; ++k) nearest[k] -= side * std::round(nearest[k] / side);
            if (nearest.squaredNorm() < reach * reach) {
              free = false;
              break;
            }
          }
        int k = 0;
        while (k < D && ++off[k] > 1) off[k++] = -1;
        if (k == D) break;
      }
      if (!free) continue;
      const std::size_t g = s.particles.add(x, r, def.density);
      grid[flat(b)].push_back(static_cast<std::uint32_t>(g));
      placed = true;
    }
    if (!placed)
      throw core::InputError(fmt::format("sample.gas_fraction = {}: could not place grain {} of {} without overlap; "
                                       "lower the gas fraction", def.solid_fraction, s.particles.size() + 1, def.grains));
  }
}

template void place_random_gas(const GasDef&, state::System<2>&);
template void place_random_gas(const GasDef&, state::System<3>&);

}  // namespace staircase::prep
