#include "path_follower.hpp"

#include <algorithm>

namespace staircase::sem::detail {

// The largest step (in units of dq) before an event, with the rates of the last consistent
// response. A contact at the apex whose status the response satisfies has none: its force grows
// along a ray from the apex inside its domain (sticking, sliding), or it stays open.
void PathFollower::first_event(double& step, std::size_t& contact, EventKind& kind, double& sign) const {
  for (std::size_t c = 0; c < net_.size(); ++c) {
    const auto g = geometry(c);
    if (at_apex(c, g)) {
      ContactStatus want;
      double want_sign;
      if (status_check(c, g, want, want_sign) == 0.0) continue;
    }
    const auto k = contact_stiffness(s_, net_, c, g.overlap);
    const double mu = net_.friction[c];
    auto consider = [&](double candidate, EventKind what, double face) {
      candidate = std::max(candidate, 0.0);
      if (candidate < step) {
        step = candidate;
        contact = c;
        kind = what;
        sign = face;
      }
    };
    if (net_.status[c] == ContactStatus::open) {
      const double gap_rate = -dn_[c];  // d(h - h_p)/dq
      const double h = g.overlap - net_.plastic_overlap[c];
      if (gap_rate > 0.0 && !associated() && in_network(c)) consider(-h / gap_rate, EventKind::closes, 0.0);
      continue;
    }
    const double f_n = normal_force(s_, net_, c, g);
    double rate_n = -k.normal * dn_[c], rate_t = -k.tangential * dt_[c];
    if (net_.status[c] == ContactStatus::sliding) {
      const double smu = net_.slide_sign[c] * mu;
      if (associated() && mu > 0.0)
        rate_n = -k.normal * k.tangential / (k.tangential + mu * mu * k.normal) * (dn_[c] + smu * dt_[c]);
    } else {
      const double f_t = net_.tangential_force[c];
      if (rate_t - mu * rate_n > 0.0) consider((mu * f_n - f_t) / (rate_t - mu * rate_n), EventKind::reaches_cone, 1.0);
      if (rate_t + mu * rate_n < 0.0) consider(-(mu * f_n + f_t) / (rate_t + mu * rate_n), EventKind::reaches_cone, -1.0);
    }
    if (rate_n < 0.0) consider(f_n / -rate_n, EventKind::opens, 0.0);
  }
}

// face: the side of the cone reached (+1, -1), which the sign of F_T does not give at the apex.
void PathFollower::apply_event(std::size_t c, EventKind kind, double face) {
  const auto g = geometry(c);
  switch (kind) {
    case EventKind::reaches_cone: {
      const double f_n = normal_force(s_, net_, c, g);
      net_.status[c] = ContactStatus::sliding;
      net_.slide_sign[c] = face != 0.0 ? face : (net_.tangential_force[c] >= 0.0 ? 1.0 : -1.0);
      net_.tangential_force[c] = net_.slide_sign[c] * net_.friction[c] * f_n;
      break;
    }
    case EventKind::opens:
      open_contact(c, g);
      prune_rattlers();
      break;
    case EventKind::closes:  // at the apex: the next consistency iteration settles its status
      net_.status[c] = net_.friction[c] > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
      net_.tangential_force[c] = 0.0;
      net_.plastic_overlap[c] = g.overlap;  // touching with zero force
      break;
    case EventKind::none:
      break;
  }
}

void PathFollower::open_contact(std::size_t c, const ContactGeometry<2>& g) {
  net_.status[c] = ContactStatus::open;
  net_.tangential_force[c] = 0.0;
  net_.plastic_overlap[c] = g.overlap;  // the gap is measured from here: it closes at h = h_p
}

}  // namespace staircase::sem::detail
