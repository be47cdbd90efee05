#include "staircase/sem/energy_ledger.hpp"

#include <variant>

namespace staircase::sem {
namespace {

bool closed(const ContactNetwork<2>& net, std::size_t c) { return net.status[c] != ContactStatus::open; }

// The elastic energy of closed contact c in geometry g.
double contact_energy(const dynamics::System<2>& s, const ContactNetwork<2>& net, std::size_t c, const ContactGeometry<2>& g) {
  const double h = g.overlap - net.plastic_overlap[c];
  if (!(h > 0.0)) return 0.0;
  return std::visit(
      [&](const auto& law) {
        const double kt = law.normal(h, net.effective_radius[c]).tangential_stiffness;
        const double f_t = net.tangential_force[c];
        return law.normal_energy(h, net.effective_radius[c]) + (kt > 0.0 ? 0.5 * f_t * f_t / kt : 0.0);
      },
      s.contact.elastic);
}

}  // namespace

double network_elastic_energy(const dynamics::System<2>& s, const ContactNetwork<2>& net) {
  double e = 0.0;
  for (std::size_t c = 0; c < net.size(); ++c)
    if (closed(net, c)) e += contact_energy(s, net, c, contact_geometry(s, net, c));
  return e;
}

EnergyLedger::ContactState EnergyLedger::contact_state(const dynamics::System<2>& s, const ContactNetwork<2>& net,
                                                       std::size_t c, double& energy) const {
  const auto g = contact_geometry(s, net, c);
  energy += contact_energy(s, net, c, g);
  // The path follower's tangential stiffness of a move is that of the overlap at its start.
  return {normal_force(s, net, c, g), net.tangential_force[c], net.plastic_overlap[c],
          contact_stiffness(s, net, c, g.overlap).tangential};
}

void EnergyLedger::start(const dynamics::System<2>& s, const ContactNetwork<2>& net) {
  start_energy_ = tracked_energy_ = network_elastic_energy(s, net);
  work_ = plastic_work_ = released_ = 0.0;
}

void EnergyLedger::book_status_changes(double energy_now) {
  released_ += tracked_energy_ - energy_now;
  tracked_energy_ = energy_now;
}

void EnergyLedger::before_move(const dynamics::System<2>& s, const ContactNetwork<2>& net, const Vec<2>& wall_stress) {
  before_.resize(net.size());
  double energy = 0.0;
  for (std::size_t c = 0; c < net.size(); ++c)
    if (closed(net, c)) before_[c] = contact_state(s, net, c, energy);
  book_status_changes(energy);
  stress_before_ = wall_stress;
  for (int k = 0; k < 2; ++k) {
    area_before_[k] = s.cell.face_area(k);
    length_before_[k] = s.cell.h(k, k);
  }
}

void EnergyLedger::after_move(const dynamics::System<2>& s, const ContactNetwork<2>& net,
                              const std::vector<double>& du_t, const Vec<2>& wall_stress) {
  // The walls: sigma and A linear along the move, so the load sigma A is quadratic in the move's
  // parameter and Simpson's rule integrates it exactly; an outward move against the load is
  // negative work.
  for (int k = 0; k < 2; ++k) {
    if (net.dofs.wall[k] < 0) continue;
    const double area_after = s.cell.face_area(k);
    const double load_a = stress_before_[k] * area_before_[k], load_b = wall_stress[k] * area_after;
    const double load_mid = 0.25 * (stress_before_[k] + wall_stress[k]) * (area_before_[k] + area_after);
    // The wall's displacement as realized: adding a small du to a wall position rounds it, by the
    // same amount move after move when du repeats; that bias would accumulate in the work.
    const double displacement = s.cell.h(k, k) - length_before_[k];
    work_ -= displacement * (load_a + 4.0 * load_mid + load_b) / 6.0;
  }
  // Sliding contacts: the plastic part of the relative displacement, against the mean force.
  double energy = 0.0;
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (!closed(net, c)) continue;
    const ContactState b = contact_state(s, net, c, energy);
    if (net.status[c] != ContactStatus::sliding) continue;
    const ContactState& a = before_[c];
    const double mean_n = 0.5 * (a.normal_force + b.normal_force), mean_t = 0.5 * (a.tangential_force + b.tangential_force);
    const double elastic_t = a.tangential_stiffness > 0.0 ? -(b.tangential_force - a.tangential_force) / a.tangential_stiffness : 0.0;
    const double plastic_t = du_t[c] - elastic_t;
    plastic_work_ += -mean_t * plastic_t + mean_n * (b.plastic_overlap - a.plastic_overlap);
  }
  tracked_energy_ = energy;
}

EnergyBalance EnergyLedger::balance(const dynamics::System<2>& s, const ContactNetwork<2>& net) {
  book_status_changes(network_elastic_energy(s, net));
  EnergyBalance b;
  b.boundary_work = work_;
  b.elastic_energy = tracked_energy_;
  b.elastic_change = tracked_energy_ - start_energy_;
  b.released = released_;
  b.friction_dissipation = plastic_work_ + released_;
  b.residual = b.boundary_work - b.elastic_change - b.friction_dissipation;
  return b;
}

}  // namespace staircase::sem
