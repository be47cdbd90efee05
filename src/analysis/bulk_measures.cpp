#include "staircase/analysis/bulk_measures.hpp"

namespace staircase::analysis {

template <int D>
BulkMeasures bulk_measures(const state::System<D>& s, const Coordination& c, double margin) {
  const auto& p = s.particles;
  BulkMeasures out;
  double region = 1.0;
  for (int k = 0; k < D; ++k) region *= s.cell.walled(k) ? std::max(0.0, s.cell.h(k, k) - 2.0 * margin) : s.cell.h(k, k);
  double volume = 0.0;
  std::size_t kept = 0, contacts = 0;
  for (std::size_t g = 0; g < p.size(); ++g) {
    bool inside = true;
    for (int k = 0; k < D && inside; ++k)
      if (s.cell.walled(k)) inside = p.x[k][g] > margin && p.x[k][g] < s.cell.h(k, k) - margin;
    if (!inside) continue;
    ++out.grains;
    volume += geometry::Particles<D>::grain_volume(p.radius[g]);
    contacts += static_cast<std::size_t>(c.contacts[g]);
    if (!c.rattler[g]) ++kept;
  }
  if (out.grains == 0 || region <= 0.0) return out;
  out.solid_fraction = volume / region;
  out.z = static_cast<double>(contacts) / static_cast<double>(out.grains);
  out.z_star = kept ? static_cast<double>(contacts) / static_cast<double>(kept) : 0.0;
  out.rattler_fraction = static_cast<double>(out.grains - kept) / static_cast<double>(out.grains);
  return out;
}

template BulkMeasures bulk_measures(const state::System<2>&, const Coordination&, double);
template BulkMeasures bulk_measures(const state::System<3>&, const Coordination&, double);

}  // namespace staircase::analysis
