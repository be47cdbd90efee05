#include "staircase/analysis/coordination.hpp"

namespace staircase::analysis {

template <int D>
double force_threshold(const state::System<D>& s, double force_tolerance) {
  double sum = 0.0;
  std::size_t touching = 0;
  for (const auto* forces : {&s.pairs.history.normal_force, &s.wall_contacts.history.normal_force})
    for (double f : *forces)
      if (f > 0.0) {
        sum += f;
        ++touching;
      }
  return touching ? force_tolerance * sum / static_cast<double>(touching) : 0.0;
}

template <int D>
Coordination coordination(const state::System<D>& s, double force_tolerance) {
  Coordination out;
  const std::size_t n = s.particles.size();
  out.rattler.assign(n, false);
  if (n == 0) return out;
  const auto& pf = s.pairs.history.normal_force;
  const auto& wf = s.wall_contacts.history.normal_force;
  const double threshold = force_threshold(s, force_tolerance);

  std::vector<bool> pair_carries(pf.size()), wall_carries(wf.size());
  for (std::size_t c = 0; c < pf.size(); ++c) pair_carries[c] = pf[c] > threshold;
  for (std::size_t c = 0; c < wf.size(); ++c) wall_carries[c] = wf[c] > threshold;

  std::vector<int> base(n, 0);
  for (std::size_t c = 0; c < wf.size(); ++c)
    if (wall_carries[c]) ++base[s.wall_contacts.particle[c]];
  const int minimum = s.contact.friction_coefficient > 0.0 ? 2 : D + 1;
  std::vector<int> count(n);
  bool changed = true;
  while (changed) {
    changed = false;
    count = base;
    for (std::size_t c = 0; c < pf.size(); ++c) {
      if (!pair_carries[c]) continue;
      const auto i = s.pairs.i[c], j = s.pairs.j[c];
      if (out.rattler[i] || out.rattler[j]) continue;
      ++count[i];
      ++count[j];
    }
    for (std::size_t g = 0; g < n; ++g)
      if (!out.rattler[g] && count[g] < minimum) {
        out.rattler[g] = true;
        changed = true;
      }
  }

  // Without friction every tangential trial "leaves" the cone |F_T| <= 0: no contact is said to slide.
  const bool frictional = s.contact.friction_coefficient > 0.0;
  std::size_t gg = 0, gw = 0, gg_star = 0, gw_star = 0, rattlers = 0;
  out.contacts.assign(n, 0);
  for (std::size_t c = 0; c < pf.size(); ++c) {
    if (!pair_carries[c]) continue;
    ++gg;
    if (frictional && s.pairs.history.sliding[c]) ++out.sliding_contacts;
    if (!out.rattler[s.pairs.i[c]] && !out.rattler[s.pairs.j[c]]) {
      ++gg_star;
      ++out.contacts[s.pairs.i[c]];
      ++out.contacts[s.pairs.j[c]];
    }
  }
  for (std::size_t c = 0; c < wf.size(); ++c) {
    if (!wall_carries[c]) continue;
    ++gw;
    if (!out.rattler[s.wall_contacts.particle[c]]) {
      ++gw_star;
      ++out.contacts[s.wall_contacts.particle[c]];
    }
  }
  for (bool r : out.rattler) rattlers += r ? 1 : 0;
  out.grain_contacts = gg;
  out.wall_contacts = gw;
  // Rattlers carry no force (theory 8.3): their contacts, whatever residual force they hold, are left out
  // of z as well as of z*, so that z = (1 - x0) z* holds exactly.
  out.z = (2.0 * static_cast<double>(gg_star) + static_cast<double>(gw_star)) / static_cast<double>(n);
  const std::size_t kept = n - rattlers;
  out.z_star = kept ? (2.0 * static_cast<double>(gg_star) + static_cast<double>(gw_star)) / static_cast<double>(kept) : 0.0;
  out.rattler_fraction = static_cast<double>(rattlers) / static_cast<double>(n);
  out.sliding_fraction = gg ? static_cast<double>(out.sliding_contacts) / static_cast<double>(gg) : 0.0;
  return out;
}

template <int D>
double solid_fraction(const state::System<D>& s) {
  double v = 0.0;
  for (double r : s.particles.radius) v += geometry::Particles<D>::grain_volume(r);
  return v / s.cell.volume();
}

template double force_threshold(const state::System<2>&, double);
template double force_threshold(const state::System<3>&, double);
template Coordination coordination(const state::System<2>&, double);
template Coordination coordination(const state::System<3>&, double);
template double solid_fraction(const state::System<2>&);
template double solid_fraction(const state::System<3>&);

}  // namespace staircase::analysis
