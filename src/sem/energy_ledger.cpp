#include "staircase/sem/energy_ledger.hpp"

#include <variant>

namespace staircase::sem {
namespace {

bool closed(const ContactNetwork<2>& net, std::size_t c) { return net.status[c] != ContactStatus::open; }

}  // namespace

double EnergyLedger::snapshot(const state::System<2>& s, const ContactNetwork<2>& net, std::vector<ContactState>& states,
                              const OverlapSource& overlaps) {
  states.resize(net.size());
  const double* overlap = overlaps ? overlaps() : nullptr;
  // One pass, one dispatch of the law: the ledger runs at every move of the path.
  return std::visit(
      [&](const auto& law) {
        double energy = 0.0;
        for (std::size_t c = 0; c < net.size(); ++c) {
          if (!closed(net, c)) continue;
          const double h = (overlap ? overlap[c] : contact_geometry(s, net, c).overlap) - net.plastic_overlap[c];
          const auto response = law.normal(h > 0.0 ? h : 0.0, net.effective_radius[c]);
          const double f_t = net.tangential_force[c], k_t = response.tangential_stiffness;
          // As normal_force() and contact_stiffness(): F_el(h - h_p), K_T of that overlap.
          states[c] = {h > 0.0 ? response.elastic_force : 0.0, f_t, net.plastic_overlap[c], k_t};
          if (h > 0.0) energy += law.normal_energy(h, net.effective_radius[c]) + (k_t > 0.0 ? 0.5 * f_t * f_t / k_t : 0.0);
        }
        return energy;
      },
      s.contact.elastic);
}

double network_elastic_energy(const state::System<2>& s, const ContactNetwork<2>& net) {
  std::vector<EnergyLedger::ContactState> states;
  return EnergyLedger::snapshot(s, net, states);
}

void EnergyLedger::start(const state::System<2>& s, const ContactNetwork<2>& net) {
  start_energy_ = tracked_energy_ = network_elastic_energy(s, net);
  work_ = plastic_work_ = released_ = 0.0;
}

void EnergyLedger::book_status_changes(double energy_now) {
  released_ += tracked_energy_ - energy_now;
  tracked_energy_ = energy_now;
}

void EnergyLedger::before_move(const state::System<2>& s, const ContactNetwork<2>& net, const Vec<2>& wall_stress) {
  if (in_step_) {
    if (step_started_) return;  // state A is the step's start
    step_started_ = true;
    step_du_t_.assign(net.size(), 0.0);
  }
  book_status_changes(snapshot(s, net, before_, overlaps_));
  stress_before_ = wall_stress;
  for (int k = 0; k < 2; ++k) {
    area_before_[k] = s.cell.face_area(k);
    length_before_[k] = s.cell.h(k, k);
  }
}

void EnergyLedger::after_move(const state::System<2>& s, const ContactNetwork<2>& net,
                              const std::vector<double>& du_t, const Vec<2>& wall_stress) {
  if (in_step_) {  // each move of a step goes from its start: the last one is the step's
    step_du_t_ = du_t;
    return;
  }
  book_move(s, net, du_t, wall_stress);
}

void EnergyLedger::begin_step() {
  in_step_ = true;
  step_started_ = false;
}

void EnergyLedger::end_step(const state::System<2>& s, const ContactNetwork<2>& net, const Vec<2>& wall_stress) {
  in_step_ = false;
  if (step_started_) book_move(s, net, step_du_t_, wall_stress);
  step_started_ = false;
}

void EnergyLedger::book_move(const state::System<2>& s, const ContactNetwork<2>& net, const std::vector<double>& du_t,
                             const Vec<2>& wall_stress) {
  const double work_before = work_, plastic_before = plastic_work_, energy_before = tracked_energy_;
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
  tracked_energy_ = snapshot(s, net, after_, overlaps_);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.status[c] != ContactStatus::sliding) continue;
    const ContactState &a = before_[c], &b = after_[c];
    const double mean_n = 0.5 * (a.normal_force + b.normal_force), mean_t = 0.5 * (a.tangential_force + b.tangential_force);
    const double elastic_t = a.tangential_stiffness > 0.0 ? -(b.tangential_force - a.tangential_force) / a.tangential_stiffness : 0.0;
    const double plastic_t = du_t[c] - elastic_t;
    plastic_work_ += -mean_t * plastic_t + mean_n * (b.plastic_overlap - a.plastic_overlap);
  }
  last_move_.work = work_ - work_before;
  last_move_.residual = last_move_.work - (tracked_energy_ - energy_before) - (plastic_work_ - plastic_before);
  last_move_.elastic_energy = tracked_energy_;
}

EnergyBalance EnergyLedger::balance(const state::System<2>& s, const ContactNetwork<2>& net) {
  book_status_changes(snapshot(s, net, after_, overlaps_));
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
