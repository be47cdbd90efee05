#include "staircase/sem/rate_complementarity.hpp"

namespace staircase::sem {
namespace {

// du_N and du_T of contact c for the DOF increment u.
std::pair<double, double> increments(const ContactNetwork<2>& net, const ContactGeometry<2>& g, std::size_t c,
                                     const Eigen::VectorXd& u) {
  Vec<2> du = Vec<2>::Zero();
  for_each_contact_term(net, c, g, [&](int dof, const Vec<2>& coefficient) { du += coefficient * u[dof]; });
  return {du.dot(g.normal), du[1] * g.normal[0] - du[0] * g.normal[1]};
}

// y_c . u = -mu K_N du_N + s K_T du_T: the rate of mu F_N - s F_T along u without slip.
double yield_rate(const ContactNetwork<2>& net, const ContactGeometry<2>& g, const SlidingCandidate& k,
                  const Eigen::VectorXd& u) {
  const auto [dn, dt] = increments(net, g, k.contact, u);
  return -k.friction * k.normal_stiffness * dn + k.sign * k.tangential_stiffness * dt;
}

}  // namespace

RateLcp assemble_rate_lcp(const ContactNetwork<2>& net, const std::vector<ContactGeometry<2>>& geometry,
                          const std::vector<SlidingCandidate>& candidates, bool associated, const Eigen::VectorXd& base,
                          const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& solve) {
  const std::size_t m = candidates.size();
  RateLcp lcp;
  lcp.base = base;
  lcp.m.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  lcp.q.resize(static_cast<Eigen::Index>(m));
  lcp.columns.reserve(m);
  const double a = associated ? 1.0 : 0.0;
  for (std::size_t d = 0; d < m; ++d) {
    const SlidingCandidate& k = candidates[d];
    const auto& g = geometry[k.contact];
    const Vec<2> t(-g.normal[1], g.normal[0]);
    const Vec<2> force = a * k.friction * k.normal_stiffness * g.normal - k.sign * k.tangential_stiffness * t;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(base.size());
    for_each_contact_term(net, k.contact, g, [&](int dof, const Vec<2>& coefficient) { rhs[dof] += coefficient.dot(force); });
    lcp.columns.push_back(solve(rhs));
  }
  for (std::size_t c = 0; c < m; ++c) {
    const SlidingCandidate& k = candidates[c];
    const auto& g = geometry[k.contact];
    lcp.q[static_cast<Eigen::Index>(c)] = yield_rate(net, g, k, base);
    for (std::size_t d = 0; d < m; ++d)
      lcp.m(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(d)) = yield_rate(net, g, k, lcp.columns[d]);
    lcp.m(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)) +=
        k.tangential_stiffness + a * k.friction * k.friction * k.normal_stiffness;
  }
  return lcp;
}

Eigen::VectorXd rate_response(const RateLcp& lcp, const Eigen::VectorXd& lambda) {
  Eigen::VectorXd u = lcp.base;
  for (std::size_t c = 0; c < lcp.columns.size(); ++c)
    if (lambda[static_cast<Eigen::Index>(c)] != 0.0) u += lambda[static_cast<Eigen::Index>(c)] * lcp.columns[c];
  return u;
}

}  // namespace staircase::sem
