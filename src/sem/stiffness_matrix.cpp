#include "staircase/sem/stiffness_matrix.hpp"

#include <variant>
#include <vector>

namespace staircase::sem {

template <int D>
ContactStiffness contact_stiffness(const state::System<D>& s, const ContactNetwork<D>& net, std::size_t c,
                                   double overlap) {
  const double h = overlap - net.plastic_overlap[c];
  const double pressed = h > 0.0 ? h : 0.0;
  return std::visit(
      [&](const auto& law) {
        const auto response = law.normal(pressed, net.effective_radius[c]);
        return ContactStiffness{response.normal_stiffness, response.tangential_stiffness,
                                law.tangential_slope(pressed, net.effective_radius[c])};
      },
      s.contact.elastic);
}

template <int D>
double normal_force(const state::System<D>& s, const ContactNetwork<D>& net, std::size_t c, const ContactGeometry<D>& g) {
  const double h = g.overlap - net.plastic_overlap[c];
  if (!(h > 0.0)) return 0.0;
  return std::visit([&](const auto& law) { return law.normal(h, net.effective_radius[c]).elastic_force; }, s.contact.elastic);
}

namespace {

// F_T of a 3D contact, in the tangent plane of its current normal.
template <int D>
Vec<D> tangential_in_plane(const ContactNetwork<D>& net, std::size_t c, const ContactGeometry<D>& g) {
  const Vec<D>& f = net.tangential_force_3d[c];
  return f - f.dot(g.normal) * g.normal;
}

// The 3D geometric terms of a grain pair, -c_k . dF/dU_l - F . dc_k/dU_l, where U_l changes the
// branch vector by b_l (translations, strains), n by (I - n n^T) b_l / d and the levers R - h/2 by
// n . b_l / 2, and the rotations turn F_T about n by half their component along n (the mean spin of
// the pair, transport_tangential_force). A sliding contact's F_T stays on the cone (its magnitude
// follows F_N through the spring part), so the Mindlin rescaling enters only a sticking one.
template <int D>
void add_geometric_3d(const state::System<D>& s, const ContactNetwork<D>& net, std::size_t c, const ContactGeometry<D>& g,
                      const ContactTerms<D>& terms, ContactStatus status, ContactBlock<D>& out) {
  if constexpr (D == 3) {
    const Vec<D> n = g.normal;
    const double f_n = normal_force(s, net, c, g);
    const Vec<D> f_t = tangential_in_plane(net, c, g);
    const Vec<D> force = f_n * n + f_t;
    const Vec<D> turn = n.cross(f_t);  // dF_T per unit twist about n
    const double inv_d = 1.0 / g.distance;
    double rescale = 0.0;  // dF_T = -rescale F_T (n . b_l): K_T falling with the overlap
    if (status == ContactStatus::sticking && !net.normal_unloading.empty() && net.normal_unloading[c]) {
      const ContactStiffness k = contact_stiffness(s, net, c, g.overlap);
      if (k.tangential > 0.0) rescale = k.tangential_slope / k.tangential;
    }
    for (int l = 0; l < terms.count; ++l) {
      const bool moves_branch = terms.is_translation[l] || terms.strain_component[l][0] >= 0;
      const Vec<D> b = moves_branch ? terms.coefficient[l] : Vec<D>(Vec<D>::Zero());
      const Vec<D> dn = (b - n.dot(b) * n) * inv_d;
      const double dlever = 0.5 * n.dot(b);
      const double twist = terms.rotation_axis[l] >= 0 ? 0.5 * n[terms.rotation_axis[l]] : 0.0;
      const Vec<D> df = f_n * dn - f_t.dot(dn) * n + twist * turn - rescale * n.dot(b) * f_t;
      for (int k = 0; k < terms.count; ++k) {
        double force_on_coefficient = 0.0;  // F . dc_k / dU_l
        if (terms.rotation_axis[k] >= 0) {
          const Vec<D> e = Vec<D>::Unit(terms.rotation_axis[k]);
          force_on_coefficient = -dlever * force.dot(e.cross(n)) - terms.lever[k] * force.dot(e.cross(dn));
        } else if (const auto [p, q] = terms.strain_component[k]; p >= 0) {
          force_on_coefficient = p == q ? force[p] * b[p] : 0.5 * (force[p] * b[q] + force[q] * b[p]);
        }
        out.block(k, l) += -terms.coefficient[k].dot(df) - force_on_coefficient;
      }
    }
  }
}

}  // namespace

template <int D>
ContactBlock<D> contact_block(const state::System<D>& s, const ContactNetwork<D>& net, std::size_t c,
                              const StiffnessParts& parts, ContactStatus status, double slide_sign) {
  using Local = Eigen::Matrix<double, D, D>;
  const ContactGeometry<D> g = contact_geometry(s, net, c);
  const ContactTerms<D> terms = contact_terms(net, c, g);
  ContactBlock<D> out;
  out.count = terms.count;
  out.dof = terms.dof;
  out.block.setZero();
  if (status == ContactStatus::open) return out;  // zeros: the pattern keeps the contact
  // Q: rows n, then an orthonormal tangent basis (t in 2D).
  Local q;
  q.row(0) = g.normal.transpose();
  if constexpr (D == 2) {
    q(1, 0) = -g.normal[1];
    q(1, 1) = g.normal[0];
  } else {
    const Vec<D> helper = std::abs(g.normal[0]) < 0.9 ? Vec<D>::UnitX() : Vec<D>::UnitY();
    const Vec<D> t1 = g.normal.cross(helper).normalized();
    q.row(1) = t1.transpose();
    q.row(2) = g.normal.cross(t1).transpose();
  }
  Local law = Local::Zero();
  if (parts.spring) {
    const ContactStiffness k = contact_stiffness(s, net, c, g.overlap);
    const double mu = net.friction[c];
    if (status == ContactStatus::sticking) {
      law = Local::Identity() * k.tangential;
      law(0, 0) = k.normal;
    } else if constexpr (D == 2) {
      const double smu = slide_sign * mu;
      if (parts.sliding_rule == SlidingRule::non_associated || mu == 0.0) {
        law(0, 0) = k.normal;
        law(1, 0) = smu * k.normal;
      } else {
        const double ka = k.normal * k.tangential / (k.tangential + mu * mu * k.normal);
        law << ka, ka * smu, ka * smu, ka * smu * smu;
      }
    } else {
      // 3D sliding: F_T = mu F_N s on the cone, s its direction (local (0, s1, s2)); the tangential
      // direction normal to s keeps its spring. Without friction, or at the apex, the normal spring only.
      law(0, 0) = k.normal;
      const Vec<D> f_t = tangential_in_plane(net, c, g);
      const double f_t_norm = f_t.norm();
      if (mu > 0.0 && f_t_norm > 0.0) {
        const Vec<D> s_local = q * (f_t / f_t_norm);
        const Eigen::Vector2d dir(s_local[1], s_local[2]);
        const Eigen::Matrix2d across = k.tangential * (Eigen::Matrix2d::Identity() - dir * dir.transpose());
        if (parts.sliding_rule == SlidingRule::non_associated) {
          law.template block<2, 1>(1, 0) = mu * k.normal * dir;
          law.template block<2, 2>(1, 1) = across;
        } else {
          const double ka = k.normal * k.tangential / (k.tangential + mu * mu * k.normal);
          law(0, 0) = ka;
          law.template block<1, 2>(0, 1) = ka * mu * dir.transpose();
          law.template block<2, 1>(1, 0) = ka * mu * dir;
          law.template block<2, 2>(1, 1) = ka * mu * mu * dir * dir.transpose() + across;
        }
      }
    }
  }
  std::array<Vec<D>, ContactTerms<D>::kMax> local;
  for (int a = 0; a < terms.count; ++a) local[a] = q * terms.coefficient[a];
  for (int a = 0; a < terms.count; ++a) {
    const Vec<D> row = law.transpose() * local[a];  // (D Q c_a)^T as a vector, row form
    for (int b = 0; b < terms.count; ++b) out.block(a, b) = row.dot(local[b]);
  }
  if constexpr (D == 2) {
    if (parts.geometric && !net.is_wall(c)) {
      const double f_n = normal_force(s, net, c, g);
      const double f_t = net.tangential_force[c];
      const double inv_d = 1.0 / g.distance;
      for (int a = 0; a < terms.count; ++a) {
        const double gn_a = terms.is_translation[a] ? local[a][0] : 0.0;
        const double gphi_a = terms.is_translation[a] ? local[a][1] : 0.0;
        const double e_a = terms.is_rotation[a] ? 1.0 : 0.0;
        for (int b = 0; b < terms.count; ++b) {
          const double gn_b = terms.is_translation[b] ? local[b][0] : 0.0;
          const double gphi_b = terms.is_translation[b] ? local[b][1] : 0.0;
          out.block(a, b) += -f_n * inv_d * gphi_a * gphi_b + f_t * inv_d * gn_a * gphi_b + 0.5 * f_t * e_a * gn_b;
        }
      }
    }
  } else {
    if (parts.geometric && !net.is_wall(c)) add_geometric_3d(s, net, c, g, terms, status, out);
  }
  return out;
}

template <int D>
Eigen::SparseMatrix<double> assemble_stiffness(const state::System<D>& s, const ContactNetwork<D>& net,
                                               const StiffnessParts& parts, const Vec<D>& wall_stress) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(net.size() * 64);
  for (std::size_t c = 0; c < net.size(); ++c) {
    const ContactBlock<D> b = contact_block(s, net, c, parts, net.status[c], net.slide_sign[c]);
    for (int i = 0; i < b.count; ++i)
      for (int j = 0; j < b.count; ++j) entries.emplace_back(b.dof[i], b.dof[j], b.block(i, j));
  }
  if (parts.load) {
    for (int k = 0; k < D; ++k) {
      if (net.dofs.wall[k] < 0) continue;
      const double load = wall_stress[k] * s.cell.face_area(k);
      for (int m = 0; m < D; ++m)
        if (m != k && net.dofs.wall[m] >= 0) entries.emplace_back(net.dofs.wall[k], net.dofs.wall[m], load / s.cell.h(m, m));
    }
    if (net.dofs.strain >= 0) {
      const double volume = s.cell.volume();
      for (int k = 0; k < D; ++k)
        for (int m = 0; m < D; ++m) entries.emplace_back(net.dofs.strain + k, net.dofs.strain + m, wall_stress[k] * volume);
    }
  }
  Eigen::SparseMatrix<double> k(net.dofs.size, net.dofs.size);
  k.setFromTriplets(entries.begin(), entries.end());
  return k;
}

template <int D>
Eigen::VectorXd out_of_balance(const state::System<D>& s, const ContactNetwork<D>& net, const Vec<D>& wall_stress) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(net.dofs.size);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.status[c] == ContactStatus::open) continue;
    const ContactGeometry<D> g = contact_geometry(s, net, c);
    const ContactTerms<D> terms = contact_terms(net, c, g);
    Vec<D> force;
    if constexpr (D == 2) {
      const Vec<2> t(-g.normal[1], g.normal[0]);
      force = normal_force(s, net, c, g) * g.normal + net.tangential_force[c] * t;
    } else {
      force = normal_force(s, net, c, g) * g.normal + tangential_in_plane(net, c, g);
    }
    for (int a = 0; a < terms.count; ++a) r[terms.dof[a]] += terms.coefficient[a].dot(force);
  }
  for (int k = 0; k < D; ++k)
    if (net.dofs.wall[k] >= 0) r[net.dofs.wall[k]] -= wall_stress[k] * s.cell.face_area(k);
  if (net.dofs.strain >= 0)
    for (int k = 0; k < D; ++k) r[net.dofs.strain + k] -= wall_stress[k] * s.cell.volume();
  return r;
}

template double normal_force(const state::System<2>&, const ContactNetwork<2>&, std::size_t, const ContactGeometry<2>&);
template double normal_force(const state::System<3>&, const ContactNetwork<3>&, std::size_t, const ContactGeometry<3>&);
template ContactStiffness contact_stiffness(const state::System<2>&, const ContactNetwork<2>&, std::size_t, double);
template ContactStiffness contact_stiffness(const state::System<3>&, const ContactNetwork<3>&, std::size_t, double);
template ContactBlock<2> contact_block(const state::System<2>&, const ContactNetwork<2>&, std::size_t,
                                       const StiffnessParts&, ContactStatus, double);
template ContactBlock<3> contact_block(const state::System<3>&, const ContactNetwork<3>&, std::size_t,
                                       const StiffnessParts&, ContactStatus, double);
template Eigen::SparseMatrix<double> assemble_stiffness(const state::System<2>&, const ContactNetwork<2>&,
                                                        const StiffnessParts&, const Vec<2>&);
template Eigen::SparseMatrix<double> assemble_stiffness(const state::System<3>&, const ContactNetwork<3>&,
                                                        const StiffnessParts&, const Vec<3>&);

template Eigen::VectorXd out_of_balance(const state::System<2>&, const ContactNetwork<2>&, const Vec<2>&);
template Eigen::VectorXd out_of_balance(const state::System<3>&, const ContactNetwork<3>&, const Vec<3>&);

}  // namespace staircase::sem
