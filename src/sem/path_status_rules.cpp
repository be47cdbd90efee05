#include "path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace staircase::sem::detail {

// du_N and du_T of every contact for the DOF increment u, in the current geometry.
void PathFollower::contact_increments(const Eigen::VectorXd& u, std::vector<double>& dn, std::vector<double>& dt) const {
  dn.resize(net_.size());
  dt.resize(net_.size());
  for (std::size_t c = 0; c < net_.size(); ++c) {
    const auto& g = geometry(c);
    Vec<2> du = Vec<2>::Zero();
    for_each_contact_term(net_, c, g, [&](int dof, const Vec<2>& coefficient) { du += coefficient * u[dof]; });
    dn[c] = du.dot(g.normal);
    dt[c] = du[1] * g.normal[0] - du[0] * g.normal[1];
  }
}

// How far the status of contact c is from consistent with the response (dn_, dt_) per unit dq:
// 0 when it is consistent (to rounding), else the violation in units of the rounding allowed, with
// the status (and slide sign) the response asks for in want, want_sign (theory 10.3, 10.3.1).
//
// Away from the apex: a sliding contact goes on sliding iff s dF_T^trial >= mu dF_N^trial, a
// sticking contact on the cone slides iff its trial increment points out of it; an open contact
// with a gap is free.
//
// At the apex the three statuses partition the trial increments (dF_N, dF_T) = -(K_N du_N, K_T du_T):
//   sticking  iff the trial lies in the cone, mu dF_N >= |dF_T|;
//   open      iff the contact does not press: du_N >= 0 (non-associated, a unilateral contact), or,
//             associated, iff du lies in the dual cone, du_N >= mu |du_T| (the plastic flow of a
//             standard material at the apex is any outward normal of the cone there: the polar
//             cone; this is the return of the trial to the apex in the metric of K^-1);
//   sliding   otherwise, on the face of the trial's side, s = sign(dF_T) (F_T = 0 says nothing):
//             then F_N grows, -K_N du_N > 0 (non-associated) or -k_a (du_N + s mu du_T) > 0.
// Each contact thus has exactly one consistent status for a given response. With the "open iff
// du_N >= 0" of a gap under the associated rule, a contact closing at the apex with a large slip
// had none (open closes it, sticking leaves the cone, sliding dilates it open again).
double PathFollower::status_check(std::size_t c, const ContactGeometry<2>& g, ContactStatus& want, double& want_sign) const {
  const double mu = net_.friction[c];
  const ContactStatus status = net_.status[c];
  want = status;
  want_sign = net_.slide_sign[c];
  const bool apex = at_apex(c, g);
  if (!apex && (status == ContactStatus::open || mu == 0.0)) return 0.0;
  const auto k = contact_stiffness(s_, net_, c, g.overlap);
  const double trial_n = -k.normal * dn_[c], trial_t = -k.tangential * dt_[c];
  const double scale = kStatusRounding * (std::abs(trial_n) * std::max(mu, 1.0) + std::abs(trial_t)) + 1e-300;
  double violation = 0.0;
  if (apex) {
    const double inside = mu * trial_n - std::abs(trial_t);  // >= 0: the trial is in the cone
    const double opening = associated() ? -trial_n - mu * k.normal * std::abs(dt_[c]) : -trial_n;  // K_N du_N [- mu K_N |du_T|]
    const double ka = mu > 0.0 && associated() ? k.normal * k.tangential / (k.tangential + mu * mu * k.normal) : k.normal;
    switch (status) {
      case ContactStatus::open: violation = -opening; break;
      case ContactStatus::sticking: violation = mu > 0.0 ? -inside : kInfinity; break;
      case ContactStatus::sliding: {
        const double s = net_.slide_sign[c];
        const double rate_n = associated() ? -ka * (dn_[c] + s * mu * dt_[c]) : trial_n;
        violation = -rate_n * k.normal / ka;  // F_N may not fall below zero (in units of K_N du)
        if (mu > 0.0) violation = std::max(violation, mu * trial_n - s * trial_t);  // the loading condition
        break;
      }
    }
    if (!(violation > scale)) return 0.0;
    if (mu > 0.0 && inside >= 0.0) {
      want = ContactStatus::sticking;
    } else if (opening >= 0.0) {
      want = ContactStatus::open;
    } else {
      want = ContactStatus::sliding;
      want_sign = trial_t >= 0.0 ? 1.0 : -1.0;
    }
    return std::min(violation, std::numeric_limits<double>::max()) / scale;
  }
  if (status == ContactStatus::sliding) {
    violation = mu * trial_n - net_.slide_sign[c] * trial_t;  // > 0: it sticks
    want = ContactStatus::sticking;
  } else if (at_cone(c, g)) {
    const double sign = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
    violation = sign * trial_t - mu * trial_n;  // > 0: it slides
    want = ContactStatus::sliding;
    want_sign = sign;
  }
  return violation > scale ? violation / scale : 0.0;
}

// Non-associated rule: the force of a sliding contact does not depend on its du_T, so a grain
// whose frictional contacts all slide has a rotation that nothing resists, and K is singular (the
// grain's rotation column vanishes). Such a status set is never the consistent one: turning the
// grain changes du_T at all its contacts in the same sense, against the slip of the contacts
// whose friction torques balance the others'; those stick. So for each grain that the flips would
// leave without a sticking contact, one is kept (or made) sticking: the one whose flip to sliding
// is the least violated, else the slider closest to sticking (mu dF_N^trial - s dF_T^trial
// largest). Its own check then tells whether it may stick. Returns those grains.
std::vector<std::uint32_t> PathFollower::keep_rotations_resisted(std::vector<Flip>& flips) const {
  std::vector<std::uint32_t> guarded;
  if (associated()) return guarded;
  std::vector<ContactStatus> next = net_.status;
  std::vector<int> flip_of(net_.size(), -1);
  for (std::size_t k = 0; k < flips.size(); ++k) {
    next[flips[k].contact] = flips[k].status;
    flip_of[flips[k].contact] = static_cast<int>(k);
  }
  std::vector<int> frictional(s_.particles.size(), 0), sticking(s_.particles.size(), 0);
  auto count = [&](std::size_t c, int sign) {
    if (next[c] == ContactStatus::open || net_.friction[c] == 0.0) return;
    for (std::uint32_t g : {net_.grain_i[c], net_.is_wall(c) ? std::uint32_t(-1) : net_.grain_j[c]}) {
      if (g == std::uint32_t(-1)) continue;
      frictional[g] += sign;
      if (next[c] == ContactStatus::sticking) sticking[g] += sign;
    }
  };
  for (std::size_t c = 0; c < net_.size(); ++c) count(c, 1);
  for (std::size_t c = 0; c < net_.size(); ++c) {
    for (std::uint32_t g : {net_.grain_i[c], net_.is_wall(c) ? std::uint32_t(-1) : net_.grain_j[c]}) {
      if (g == std::uint32_t(-1) || !net_.in_network[g] || frictional[g] == 0 || sticking[g] > 0) continue;
      // Grain g has no sticking contact: choose the one to keep sticking among its sliders.
      std::size_t best = net_.size();
      double best_score = -kInfinity;
      bool best_is_flip = false;
      for (std::size_t d = 0; d < net_.size(); ++d) {
        if (next[d] != ContactStatus::sliding || net_.friction[d] == 0.0) continue;
        if (net_.grain_i[d] != g && (net_.is_wall(d) || net_.grain_j[d] != g)) continue;
        const bool is_flip = flip_of[d] >= 0 && net_.status[d] == ContactStatus::sticking;
        double score;
        if (is_flip) {
          score = -flips[flip_of[d]].violation;
        } else {
          const auto k = contact_stiffness(s_, net_, d, geometry(d).overlap);
          score = d < dn_.size() ? -net_.friction[d] * k.normal * dn_[d] + net_.slide_sign[d] * k.tangential * dt_[d] : 0.0;
        }
        if ((is_flip && !best_is_flip) || ((is_flip == best_is_flip) && score > best_score)) {
          best = d;
          best_score = score;
          best_is_flip = is_flip;
        }
      }
      if (best == net_.size()) continue;
      count(best, -1);
      next[best] = ContactStatus::sticking;
      count(best, 1);
      if (best_is_flip) {
        flips[flip_of[best]].status = ContactStatus::sticking;  // dropped below
      } else {
        flip_of[best] = static_cast<int>(flips.size());
        flips.push_back({best, ContactStatus::sticking, net_.slide_sign[best], 0.0});
      }
      guarded.push_back(g);
    }
  }
  // A flip "to" the status the contact has is none.
  flips.erase(std::remove_if(flips.begin(), flips.end(),
                             [&](const Flip& f) { return f.status == net_.status[f.contact] && f.sign == net_.slide_sign[f.contact]; }),
              flips.end());
  return guarded;
}

// Statuses that rounding or a correction left outside their domain: a sticking force beyond the
// cone is put on it (sliding); a closed contact that the corrections pulled apart (h < h_p, no
// force) is put back to touching, at the apex, where the next consistency iteration settles its
// status (opening it here, before the response says so, started cycles of events at one load).
bool PathFollower::sanitize_statuses() {
  bool changed = false;
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open) continue;
    const auto g = geometry(c);
    if (g.overlap < net_.plastic_overlap[c]) {
      if (net_.plastic_overlap[c] - g.overlap > kApexGap * mean_overlap_) changed = true;  // more than rounding
      net_.plastic_overlap[c] = g.overlap;
      net_.tangential_force[c] = 0.0;
      continue;
    }
    const double f_n = normal_force(s_, net_, c, g);
    const double mu = net_.friction[c];
    if (net_.status[c] == ContactStatus::sticking && std::abs(net_.tangential_force[c]) > mu * f_n * (1.0 + kConeRounding)) {
      net_.status[c] = ContactStatus::sliding;
      net_.slide_sign[c] = net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0;
      net_.tangential_force[c] = net_.slide_sign[c] * mu * f_n;
      ++events_;
      changed = true;
    }
  }
  return changed;
}

}  // namespace staircase::sem::detail
