// `staircase bench dem`: time steps of a fixed periodic (or walled) cell on a given packing, the
// same measurement as LAMMPS's "Loop time" (set-up excluded), reported per particle-step.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "commands.hpp"
#include "staircase/core/multiversion.hpp"
#include "staircase/analysis/coordination.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/io/config.hpp"
#include "staircase/experiment/sample_loader.hpp"
#include "staircase/experiment/system_builder.hpp"

namespace staircase::cli {
namespace {

long peak_resident_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

template <class V>
std::size_t bytes_of(const V& v) {
  return v.capacity() * sizeof(typename V::value_type);
}

// Bytes held by the state arrays and the contact lists with their per-pair caches (what a bigger
// packing costs); the force loop's per-pair scratch, (2d + 1) doubles per pair in 3D, comes on top.
template <int D>
std::size_t state_bytes(const state::System<D>& s) {
  std::size_t b = 0;
  const auto& p = s.particles;
  for (const auto* group : {&p.x, &p.v, &p.f})
    for (const auto& a : *group) b += bytes_of(a);
  for (const auto* group : {&p.w, &p.torque})
    for (const auto& a : *group) b += bytes_of(a);
  b += bytes_of(p.id) + bytes_of(p.angle) + bytes_of(p.radius) + bytes_of(p.mass) + bytes_of(p.inertia) +
       bytes_of(p.inv_mass) + bytes_of(p.inv_inertia);
  b += bytes_of(s.pairs.i) + bytes_of(s.pairs.j);
  for (const auto& a : s.pairs.image) b += bytes_of(a);
  for (const auto& a : s.pairs.history.tangential_force) b += bytes_of(a);
  b += bytes_of(s.pairs.history.normal_force) + bytes_of(s.pairs.history.tangential_stiffness) +
       bytes_of(s.pairs.history.sliding);
  b += bytes_of(s.pairs.contact_distance) + bytes_of(s.pairs.effective_radius) + bytes_of(s.pairs.effective_mass) +
       bytes_of(s.pairs.gap_at_build);
  b += bytes_of(s.neighbors.incidence().offsets) + bytes_of(s.neighbors.incidence().entries);
  return b;
}

template <int D>
int bench(const io::Config& config, const BenchArgs& args) {
  state::System<D> s = experiment::build_system<D>(config);
  if (args.time_step > 0.0) s.time_step = args.time_step;
  for (int k = 0; k < D; ++k) {
    s.cell.driver[k].control = geometry::AxisControl::strain_rate;
    s.cell.driver[k].strain_rate = 0.0;
  }
  dynamics::prepare(s);
  const auto start = std::chrono::steady_clock::now();
  for (long long k = 0; k < args.steps; ++k) dynamics::step(s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(s.particles.size());
  const auto coordination = analysis::coordination(s);
  std::printf("kernels: %s\n", core::kernel_level());
  std::printf("particles: %zu\nsteps: %lld\nthreads: %d\ntime step: %.6g\n", s.particles.size(), args.steps,
              omp_get_max_threads(), s.time_step);
  std::printf("contacts per particle: %.4f\ncandidate pairs per particle: %.4f\nneighbour list builds: %lld\n",
              coordination.z, static_cast<double>(s.pairs.size()) / n, static_cast<long long>(s.neighbors.builds()));
  std::printf("loop seconds: %.6f\n", seconds);
  std::printf("microseconds per particle-step: %.6f\n", 1e6 * seconds / (n * static_cast<double>(args.steps)));
  std::printf("state bytes per particle: %.1f\npeak resident KiB per particle: %.3f\n",
              static_cast<double>(state_bytes(s)) / n, static_cast<double>(peak_resident_kib()) / n);
  return 0;
}

}  // namespace

int bench_dem_command(const BenchArgs& args) {
  if (args.threads > 0) omp_set_num_threads(args.threads);
  std::vector<std::string> sets = args.sets;
  sets.insert(sets.begin(), "sample.from=" + args.sample);
  bool dim_given = false;
  for (const auto& s : args.sets) dim_given |= s.rfind("sample.dim=", 0) == 0;
  if (!dim_given) sets.insert(sets.begin(), "sample.dim=" + std::to_string(experiment::detect_sample_dimension(args.sample)));
  const io::Config config = io::Config::parse("", "<bench>", sets);
  if (args.threads == 0 && config.integer("integration.threads") > 0)
    omp_set_num_threads(static_cast<int>(config.integer("integration.threads")));
  return config.dim() == 2 ? bench<2>(config, args) : bench<3>(config, args);
}

}  // namespace staircase::cli
