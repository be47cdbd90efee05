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

// y . u: the rate w of the variable along u without any multiplier.
double trial_rate(const ContactNetwork<2>& net, const ContactGeometry<2>& g, const RateVariable& v, const Eigen::VectorXd& u) {
  const auto [dn, dt] = increments(net, g, v.contact, u);
  return v.yield_normal * (-v.normal_stiffness * dn) + v.yield_tangential * (-v.tangential_stiffness * dt);
}

}  // namespace

RateVariable cone_face(std::size_t contact, double sign, double friction, double normal_stiffness,
                       double tangential_stiffness, bool associated) {
  RateVariable v;
  v.contact = contact;
  v.mode = sign > 0.0 ? RateMode::slide_positive : RateMode::slide_negative;
  v.yield_normal = friction;
  v.yield_tangential = -sign;
  v.flow_normal = associated ? friction * normal_stiffness : 0.0;
  v.flow_tangential = -sign * tangential_stiffness;
  v.normal_stiffness = normal_stiffness;
  v.tangential_stiffness = tangential_stiffness;
  return v;
}

std::vector<RateVariable> apex_variables(std::size_t contact, double friction, double normal_stiffness,
                                         double tangential_stiffness, bool associated) {
  std::vector<RateVariable> v;
  if (friction > 0.0) {
    v.push_back(cone_face(contact, 1.0, friction, normal_stiffness, tangential_stiffness, associated));
    v.push_back(cone_face(contact, -1.0, friction, normal_stiffness, tangential_stiffness, associated));
  }
  if (!associated || friction == 0.0) {
    RateVariable open;
    open.contact = contact;
    open.mode = RateMode::open;
    open.yield_normal = 1.0;
    open.flow_normal = normal_stiffness;
    open.normal_stiffness = normal_stiffness;
    open.tangential_stiffness = tangential_stiffness;
    v.push_back(open);
  }
  return v;
}

RateLcp assemble_rate_lcp(const ContactNetwork<2>& net, const std::vector<ContactGeometry<2>>& geometry,
                          const std::vector<RateVariable>& variables, const Eigen::VectorXd& base,
                          const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& solve) {
  const auto m = static_cast<Eigen::Index>(variables.size());
  RateLcp lcp;
  lcp.base = base;
  lcp.m.resize(m, m);
  lcp.q.resize(m);
  lcp.columns.reserve(variables.size());
  for (const RateVariable& v : variables) {
    const auto& g = geometry[v.contact];
    const Vec<2> t(-g.normal[1], g.normal[0]);
    const Vec<2> force = v.flow_normal * g.normal + v.flow_tangential * t;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(base.size());
    for_each_contact_term(net, v.contact, g, [&](int dof, const Vec<2>& coefficient) { rhs[dof] += coefficient.dot(force); });
    lcp.columns.push_back(solve(rhs));
  }
  for (Eigen::Index r = 0; r < m; ++r) {
    const RateVariable& v = variables[static_cast<std::size_t>(r)];
    const auto& g = geometry[v.contact];
    lcp.q[r] = trial_rate(net, g, v, base);
    for (Eigen::Index c = 0; c < m; ++c) {
      const RateVariable& u = variables[static_cast<std::size_t>(c)];
      lcp.m(r, c) = trial_rate(net, g, v, lcp.columns[static_cast<std::size_t>(c)]);
      if (u.contact == v.contact) lcp.m(r, c) += v.yield_normal * u.flow_normal + v.yield_tangential * u.flow_tangential;
    }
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
