// Micro-benchmarks of the DEM step on a compressed simple cubic (3D) or square (2D) lattice in a
// periodic cell: every grain has 2d contacts, like a dense packing, and no file is needed.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <random>

#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

template <int D>
state::System<D> compressed_lattice(int per_side) {
  state::System<D> s;
  const double a = 1e-3, spacing = 0.9995 * a;
  s.cell.h = Mat<D>::Identity() * (spacing * per_side);
  s.cell.h_start = s.cell.h;
  for (int k = 0; k < D; ++k) s.cell.boundary[k] = geometry::AxisBoundary::periodic;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  const int total = D == 2 ? per_side * per_side : per_side * per_side * per_side;
  for (int n = 0; n < total; ++n) {
    Vec<D> x;
    int rest = n;
    for (int k = 0; k < D; ++k) {
      x[k] = (rest % per_side + 0.5) * spacing;
      rest /= per_side;
    }
    const auto g = s.particles.add(x, 0.5 * a, 2500.0);
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = jitter(rng);
    s.particles.set_velocity(g, v);
  }
  s.contact.elastic = contact::HertzMindlin{70e9, 0.3};
  s.contact.friction_coefficient = 0.3;
  s.contact.damping_ratio = 0.1;
  s.neighbors.skin = 0.2 * a;
  s.time_step = 3.4e-7;
  dynamics::prepare(s);
  return s;
}

template <int D>
static void BM_Step(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  auto s = compressed_lattice<D>(static_cast<int>(state.range(0)));
  for (auto _ : state) dynamics::step(s);
  // Inverted rate of particle-steps: seconds per particle-step (shown in us by the unit below).
  state.counters["per_particle_step"] = benchmark::Counter(
      static_cast<double>(s.particles.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Step<3>)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<2>)->Args({64, 1})->Args({64, 2})->Unit(benchmark::kMicrosecond);
