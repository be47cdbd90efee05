#include "path_follower.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "staircase/sem/lemke.hpp"
#include "staircase/sem/rate_complementarity.hpp"

namespace staircase::sem::detail {

// The closed frictional contacts of the given grains.
std::vector<std::size_t> PathFollower::contacts_of(const std::vector<std::uint32_t>& grains) const {
  std::vector<bool> of(s_.particles.size(), false);
  for (std::uint32_t g : grains) of[g] = true;
  std::vector<std::size_t> contacts;
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open || net_.friction[c] == 0.0) continue;
    if (of[net_.grain_i[c]] || (!net_.is_wall(c) && of[net_.grain_j[c]])) contacts.push_back(c);
  }
  return contacts;
}

// The contacts whose flips cycle (flipped at least twice), and the other closed contacts of a
// grain that two of them share: such a grain typically has every contact sliding, a rotation no
// slider resists, and needs one of its contacts to stick.
std::vector<std::size_t> PathFollower::cycling_contacts(const std::vector<int>& flipped) const {
  std::vector<int> touches(s_.particles.size(), 0);
  std::vector<bool> chosen(net_.size(), false);
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (flipped[c] < 2) continue;
    chosen[c] = true;
    ++touches[net_.grain_i[c]];
    if (!net_.is_wall(c)) ++touches[net_.grain_j[c]];
  }
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open) continue;
    if (touches[net_.grain_i[c]] >= 2 || (!net_.is_wall(c) && touches[net_.grain_j[c]] >= 2)) chosen[c] = true;
  }
  std::vector<std::size_t> contacts;
  for (std::size_t c = 0; c < net_.size(); ++c)
    if (chosen[c]) contacts.push_back(c);
  return contacts;
}

// Every combination of the statuses of the given contacts (the others as they are): at the apex
// the statuses open, sticking and sliding on either face, elsewhere sticking or sliding (an open
// contact with a gap is consistent whatever the response). The first consistent combination is
// kept and its response returned in u; if none is, the statuses are restored. A consistent
// combination exists and is unique when the incremental problem is well posed; the flips of a
// guess-solve-check iteration, which changes every inconsistent contact at once, can cycle
// around it (two contacts of one grain, each consistent only when the other has flipped).
PathFollower::Enumeration PathFollower::enumerate(double direction, const std::vector<std::size_t>& contacts, Eigen::VectorXd& u) {
  struct Option {
    ContactStatus status;
    double sign;
  };
  std::vector<std::vector<Option>> options;
  std::size_t combinations = 1;
  for (std::size_t c : contacts) {
    const auto g = geometry(c);
    const bool frictional = net_.friction[c] > 0.0;
    std::vector<Option> o;
    if (at_apex(c, g)) {
      o.push_back({ContactStatus::open, 1.0});
      if (frictional) o.push_back({ContactStatus::sticking, 1.0});
      o.push_back({ContactStatus::sliding, 1.0});
      if (frictional) o.push_back({ContactStatus::sliding, -1.0});
    } else if (net_.status[c] != ContactStatus::open && frictional) {
      o.push_back({ContactStatus::sticking, 1.0});
      // Sliding only on the cone: a contact inside it cannot slide, and set sliding there it
      // would jump onto the cone at the next move (F_T = s mu F_N), a force jump that no
      // response predicted (3.9e-2 P a at one step of the 4900-disk path, which the corrections
      // then took tens of iterations to remove).
      if (on_cone(c, g)) o.push_back({ContactStatus::sliding, net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0});
    } else {
      o.push_back({net_.status[c], net_.slide_sign[c]});
    }
    combinations *= o.size();
    if (combinations > kMaxCombinations) return {};
    options.push_back(std::move(o));
  }
  struct Saved {
    ContactStatus status;
    double sign, tangential_force, plastic_overlap;
  };
  std::vector<Saved> saved;
  for (std::size_t c : contacts) saved.push_back({net_.status[c], net_.slide_sign[c], net_.tangential_force[c], net_.plastic_overlap[c]});
  auto set = [&](std::size_t k, const Option& o) {
    const std::size_t c = contacts[k];
    net_.status[c] = o.status;
    net_.slide_sign[c] = o.sign;
    net_.tangential_force[c] = saved[k].tangential_force;
    net_.plastic_overlap[c] = saved[k].plastic_overlap;
    if (o.status == ContactStatus::open) open_contact(c, geometry(c));
  };
  Enumeration e;
  std::vector<std::size_t> index(contacts.size(), 0), chosen;
  double best_work = 0.0;
  const Eigen::VectorXd b = load_vector(direction);  // no grain leaves the network here
  for (std::size_t combination = 0; combination < combinations; ++combination) {
    for (std::size_t k = 0, rest = combination; k < contacts.size(); ++k) {
      index[k] = rest % options[k].size();
      rest /= options[k].size();
      set(k, options[k][index[k]]);
    }
    ++e.tried;
    std::vector<Flip> none;
    if (!keep_rotations_resisted(none).empty()) continue;  // a grain would turn freely: K singular
    if (!factor()) continue;
    const Eigen::VectorXd trial = response(direction);
    ++status_iterations_;
    if (!trial.allFinite()) continue;
    contact_increments(trial, dn_, dt_);
    bool consistent = true;
    for (std::size_t c = 0; c < net_.size() && consistent; ++c) {
      if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
      ContactStatus want;
      double want_sign;
      consistent = status_check(c, geometry(c), want, want_sign) == 0.0;
    }
    if (!consistent) continue;
    // Several consistent combinations: the response is not unique (a grain may roll on one
    // contact or on another). The one kept has the largest second-order work b . u, the lowest
    // incremental potential u.K u / 2 - b.u = -b.u / 2 of a symmetric tangent: the softest branch.
    const double work = b.dot(trial);
    if (e.consistent++ == 0 || work > best_work) {
      chosen = index;
      u = trial;
      best_work = work;
    }
  }
  ++status_enumerations_;
  if (e.consistent > 1) ++ambiguous_statuses_;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (e.consistent > 0) {
      set(k, options[k][chosen[k]]);
      if (saved[k].status != net_.status[contacts[k]] || saved[k].sign != net_.slide_sign[contacts[k]]) ++status_flips_;
    } else {
      set(k, {saved[k].status, saved[k].sign});
      net_.plastic_overlap[contacts[k]] = saved[k].plastic_overlap;
    }
  }
  if (e.consistent > 0) {
    factor();
    contact_increments(u, dn_, dt_);
  }
  return e;
}

// The statuses of the contacts on their cone or at its apex decided at once, as the linear
// complementarity problem they form (rate_complementarity.hpp), by Lemke's method: a complete
// pivoting method where the flips of the iteration below cycle or stall. False, with the
// statuses as they were, when the LCP ends on a ray (the note gives its evidence) or the statuses
// it gives leave K singular.
//
// Non-associated, an apex contact enters the LCP with one face and its opening (see below), so an
// opening keeps the tangential spring that a real opening drops: the solution's response is then
// not the tangent's, and other contacts come out inconsistent. Such contacts are opened outright
// and the LCP solved again without them; their own check then says whether they may stay open.
// flipped: how often the iteration flipped each contact (the warm start leaves those out of its
// guess).
bool PathFollower::complementarity_response(double direction, const std::vector<int>& flipped, Eigen::VectorXd& u, std::string& note) {
  const std::vector<ContactStatus> saved_status = net_.status;
  const std::vector<double> saved_sign = net_.slide_sign, saved_force = net_.tangential_force;
  const std::vector<double> saved_plastic = net_.plastic_overlap;
  // A round prunes the grains that its solution leaves without enough contacts: a failed round's
  // pruning goes with its statuses, or the next round would skip closed contacts of grains it
  // holds pinned out of the network.
  const std::vector<bool> saved_in_network = net_.in_network;
  const std::vector<double> saved_failed_rejoin = failed_rejoin_q_;
  auto restore_statuses = [&] {
    net_.status = saved_status;
    net_.slide_sign = saved_sign;
    net_.tangential_force = saved_force;
    net_.plastic_overlap = saved_plastic;
    net_.in_network = saved_in_network;
    failed_rejoin_q_ = saved_failed_rejoin;
  };
  std::vector<std::uint8_t> released(net_.size(), 0);
  for (int round = 0;; ++round) {
    std::vector<std::size_t> opened_apex;
    if (complementarity_round(direction, released, flipped, u, note, opened_apex)) return true;
    restore_statuses();
    if (opened_apex.empty() || round + 1 >= kMaxApexReleaseRounds) return false;
    for (std::size_t c : opened_apex) released[c] = 1;
  }
}

// One LCP solution with the apex contacts marked in released opened beforehand. True with u and
// the statuses of a consistent solution; else false, the statuses left to the caller to restore,
// and opened_apex the apex contacts that the solution opened with their tangential spring kept.
bool PathFollower::complementarity_round(double direction, const std::vector<std::uint8_t>& released, const std::vector<int>& flipped,
                           Eigen::VectorXd& u, std::string& note, std::vector<std::size_t>& opened_apex) {
  ++lcp_solves_;
  const std::vector<ContactStatus> prior_status = net_.status;
  const std::vector<double> prior_sign = net_.slide_sign;
  std::vector<RateVariable> variables;
  std::vector<std::size_t> apex;
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (!in_network(c)) continue;
    const auto& g = geometry(c);
    const double mu = net_.friction[c];
    const auto k = contact_stiffness(s_, net_, c, g.overlap);
    if (at_apex(c, g)) {
      if (released[c]) {
        open_contact(c, g);
        continue;
      }
      apex.push_back(c);
      if (net_.status[c] == ContactStatus::open) net_.plastic_overlap[c] = g.overlap;  // touching
      net_.status[c] = mu > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
      net_.tangential_force[c] = 0.0;
      continue;
    }
    if (net_.status[c] == ContactStatus::open || mu == 0.0) continue;
    if (net_.status[c] != ContactStatus::sliding && !on_cone(c, g)) continue;
    const double sign = net_.status[c] == ContactStatus::sliding ? net_.slide_sign[c]
                                                                  : (net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0);
    variables.push_back(cone_face(c, sign, mu, k.normal, k.tangential, associated()));
    net_.status[c] = ContactStatus::sticking;
    net_.slide_sign[c] = sign;
  }
  // A fresh K0: near q1 the response amplifies the drift of the geometric terms of an older one,
  // and the solution's statuses must be checked on the tangent the LCP was formed with.
  refactor_pending_ = true;
  if (!factor()) {
    note = " (the tangent with every contact on its cone or apex sticking is singular)";
    return false;
  }
  const Eigen::VectorXd base = response(direction);
  ++status_iterations_;
  contact_increments(base, dn_, dt_);
  for (std::size_t c : apex) {
    // Non-associated, the two faces of the apex would give the LCP a null direction (their slips
    // cancel: lambda+ = lambda- changes nothing), on which Lemke's method can end: the face is
    // the one the sticking response pushes the tangential force towards.
    const auto k = contact_stiffness(s_, net_, c, geometry(c).overlap);
    const double face = -k.tangential * dt_[c] >= 0.0 ? 1.0 : -1.0;
    for (const RateVariable& v : apex_variables(c, net_.friction[c], k.normal, k.tangential, associated()))
      if (associated() || v.mode == RateMode::open || (v.mode == RateMode::slide_positive) == (face > 0.0)) variables.push_back(v);
  }
  geometry(0);
  const RateLcp lcp = assemble_rate_lcp(net_, geometry_cache_, variables, base,
                                        [&](const Eigen::VectorXd& r) { return solver_.solve(r); });
  LcpOptions lcp_options;
  lcp_options.threads = serial_.saved();  // the caller's threads: the path itself runs on one
  // The warm start's guess: the variables of contacts that slide on that face, or are open, in
  // the statuses the iteration left, but for those it flipped. Lemke's path from the guess
  // brings in what it misses in a few pivots, but seldom takes out a variable it should not
  // hold (a contact the iteration made slide where it sticks), and the contacts it flipped are
  // where it is wrong.
  if (def_.warm_lcp) {
    lcp_options.start.reserve(variables.size());
    for (const RateVariable& v : variables) {
      const ContactStatus before = prior_status[v.contact];
      const bool slides_on_face =
          before == ContactStatus::sliding && (prior_sign[v.contact] > 0.0) == (v.mode == RateMode::slide_positive);
      const bool guessed = v.mode == RateMode::open ? before == ContactStatus::open : slides_on_face;
      const bool was_flipped = v.contact < flipped.size() && flipped[v.contact] > 0;
      lcp_options.start.push_back(guessed && !was_flipped);
    }
  }
  const LcpResult solution = solve_lcp_lemke(lcp.m, lcp.q, lcp_options);
  if (solution.warm_started) ++lcp_warm_solves_;
  if (solution.status != LcpStatus::solved) {
    if (solution.status == LcpStatus::ray) {
      // The ray's multipliers: lambda >= 0 on the contacts it makes slide or open, along which the
      // form lambda . M lambda, the second-order work of those plastic rates in the LCP's metric,
      // is negative.
      const Eigen::VectorXd& ray = solution.ray;
      note = fmt::format(" (Lemke's method on the {} status variables of the contacts on their cone or apex ends on a "
                         "secondary ray after {} pivots: plastic rates on {} of them with lambda . M lambda = {:.3g} "
                         "lambda . D lambda)",
                         variables.size(), solution.pivots, (ray.array() > 0.0).count(),
                         ray.dot(lcp.m * ray) / ray.dot(lcp.m.diagonal().cwiseProduct(ray)));
    } else {
      note = fmt::format(" (Lemke's method on the {} status variables of the contacts on their cone or apex: {} after {} pivots)",
                         variables.size(), to_string(solution.status), solution.pivots);
    }
    return false;
  }
  // The statuses of the solution: a positive multiplier slides (or opens) its contact.
  std::vector<std::uint8_t> face_pos(net_.size(), 0), face_neg(net_.size(), 0), opens(net_.size(), 0);
  for (std::size_t k = 0; k < variables.size(); ++k) {
    if (!(solution.z[static_cast<Eigen::Index>(k)] > 0.0)) continue;
    const RateVariable& v = variables[k];
    (v.mode == RateMode::open ? opens : v.mode == RateMode::slide_positive ? face_pos : face_neg)[v.contact] = 1;
  }
  for (const RateVariable& v : variables) {
    const std::size_t c = v.contact;
    const auto& g = geometry(c);
    if (opens[c] || (associated() && face_pos[c] && face_neg[c])) {
      open_contact(c, g);
    } else if (face_pos[c] || face_neg[c]) {
      net_.status[c] = ContactStatus::sliding;
      net_.slide_sign[c] = face_pos[c] ? 1.0 : -1.0;
      net_.tangential_force[c] = net_.slide_sign[c] * net_.friction[c] * normal_force(s_, net_, c, g);
    }
  }
  prune_rattlers();
  if (!factor()) {
    note = " (the statuses of the complementarity solution leave the tangent singular)";
    return false;
  }
  u = response(direction);
  ++status_iterations_;
  if (!u.allFinite()) {
    note = " (the statuses of the complementarity solution leave the tangent singular)";
    return false;
  }
  contact_increments(u, dn_, dt_);
  std::size_t inconsistent = 0;
  for (std::size_t c = 0; c < net_.size(); ++c) {
    if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
    ContactStatus want;
    double want_sign;
    if (status_check(c, geometry(c), want, want_sign) > 0.0) ++inconsistent;
  }
  if (inconsistent == 0) return true;
  if (!associated())
    for (std::size_t c : apex)
      if (opens[c]) opened_apex.push_back(c);
  note = fmt::format(" ({} contacts inconsistent with the complementarity solution)", inconsistent);
  return false;
}

// Solves for the response to a unit dq with statuses made consistent with it (theory 10.3).
bool PathFollower::consistent_response(double direction, Eigen::VectorXd& u, std::string& failure) {
  std::vector<int> flipped(net_.size(), 0);
  bool guard_enumerated = false;  // the grains without a sticking contact were enumerated once
  bool cycle_enumerated = false;  // so were the contacts that cycled
  std::string cycle_note;
  unsettled_grains_.clear();
  prune_rattlers();
  {  // events may have left a grain with no sticking contact
    std::vector<Flip> start;
    keep_rotations_resisted(start);
    for (const Flip& f : start) net_.status[f.contact] = f.status;
  }
  for (int iteration = 0; iteration < kMaxStatusIterations; ++iteration) {
    if (!factor()) {
      std::string note;
      if (complementarity_response(direction, flipped, u, note)) return true;
      failure = "singular consistent system (the factorization found no pivot)" + note;
      return false;
    }
    u = response(direction);
    ++status_iterations_;
    if (!u.allFinite()) {
      std::string note;
      if (complementarity_response(direction, flipped, u, note)) return true;
      failure = "singular consistent system (non-finite response)" + note;
      return false;
    }
    contact_increments(u, dn_, dt_);
    std::vector<Flip> flips;
    std::size_t worst = 0;
    double worst_violation = 0.0;
    for (std::size_t c = 0; c < net_.size(); ++c) {
      if (net_.status[c] == ContactStatus::open && !in_network(c)) continue;
      const auto g = geometry(c);
      Flip f{c, net_.status[c], net_.slide_sign[c], 0.0};
      const double violation = status_check(c, g, f.status, f.sign);
      f.violation = violation;
      if (violation > 0.0) {
        if (violation > worst_violation) {
          worst_violation = violation;
          worst = flips.size();
        }
        flips.push_back(f);
      }
    }
    if (flips.empty()) return true;
    // All at once first; one at a time (the worst) if that does not settle.
    if (iteration >= kMaxStatusIterations / 2) flips = {flips[worst]};
    std::vector<std::size_t> inconsistent;
    for (const Flip& f : flips) inconsistent.push_back(f.contact);
    const std::vector<Flip> unguarded = flips;
    const std::vector<std::uint32_t> guarded = keep_rotations_resisted(flips);
    if (flips.empty() && guard_enumerated) flips = unguarded;
    if (flips.empty()) {
      guard_enumerated = true;
      // Every inconsistent contact is the last sticking one of its grain: which of the grain's
      // contacts stick (with the other inconsistent contacts and those that cycled) is decided by
      // trying them all.
      std::vector<std::size_t> contacts = contacts_of(guarded);
      for (std::size_t c : cycling_contacts(flipped)) contacts.push_back(c);
      contacts.insert(contacts.end(), inconsistent.begin(), inconsistent.end());
      std::sort(contacts.begin(), contacts.end());
      contacts.erase(std::unique(contacts.begin(), contacts.end()), contacts.end());
      const Enumeration e = enumerate(direction, contacts, u);
      if (e.consistent > 0) return true;
      if (expel_weak_grains(contacts)) continue;
      // None with the rest of the network as it is: the flips go on, as asked, over the whole network.
      flips = unguarded;
    }
    // A contact that keeps flipping while it carries almost no force is about to open: its status
    // is undecided only by rounding, so it is opened rather than allowed to stall the path.
    bool opened = false;
    for (const Flip& f : flips) {
      const auto g = geometry(f.contact);
      if (++flipped[f.contact] >= 3 && net_.status[f.contact] != ContactStatus::open && !at_apex(f.contact, g) &&
          normal_force(s_, net_, f.contact, g) < kFlickerForce * mean_normal_force_) {
        open_contact(f.contact, g);
        opened = true;
        ++flicker_openings_;
      }
    }
    if (opened) {
      prune_rattlers();
      continue;
    }
    // A contact sent back to a status it had already left: the flips cycle. The statuses of the
    // contacts that cycle are then tried in every combination, the others kept (see enumerate).
    // If none is consistent, the flips go on (other contacts may have to change too).
    if (!cycle_enumerated &&
        std::any_of(flips.begin(), flips.end(), [&](const Flip& f) { return flipped[f.contact] >= kCycleFlips; })) {
      cycle_enumerated = true;
      const std::vector<std::size_t> cycling = cycling_contacts(flipped);
      const Enumeration e = enumerate(direction, cycling, u);
      if (e.consistent > 0) return true;
      if (expel_weak_grains(cycling)) continue;
      if (e.tried > 0)
        cycle_note = fmt::format(" (none of the {} combinations of the statuses of the {} contacts that cycled either)",
                                 e.tried, cycling.size());
    }
    for (const Flip& f : flips) {
      if (f.status == ContactStatus::open) {
        open_contact(f.contact, geometry(f.contact));
      } else {
        net_.status[f.contact] = f.status;
        net_.slide_sign[f.contact] = f.sign;
      }
      ++status_flips_;
    }
    if (std::any_of(flips.begin(), flips.end(), [](const Flip& f) { return f.status == ContactStatus::open; }))
      prune_rattlers();
  }
  std::string note;
  if (complementarity_response(direction, flipped, u, note)) return true;
  failure = fmt::format("no consistent set of contact statuses after {} iterations{}{}", kMaxStatusIterations, cycle_note, note);
  return false;
}

}  // namespace staircase::sem::detail
