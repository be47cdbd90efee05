#include "staircase/limit/indeterminacy.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <SuiteSparseQR.hpp>

namespace staircase::limit {
namespace {

using Long = SuiteSparse_long;
static_assert(std::is_same_v<Long, long>, "SuiteSparse_long is the index type of EquilibriumMatrix");

Vec<2> tangent(const Vec<2>& n) { return Vec<2>(-n[1], n[0]); }

// Two unit vectors spanning the tangent plane of n (3D).
std::array<Vec<3>, 2> tangent_basis(const Vec<3>& n) {
  const Vec<3> helper = std::abs(n[0]) < 0.9 ? Vec<3>::UnitX() : Vec<3>::UnitY();
  const Vec<3> t1 = n.cross(helper).normalized();
  return {t1, n.cross(t1)};
}

}  // namespace

long long sparse_rank(Eigen::SparseMatrix<double, Eigen::ColMajor, long>& a, double tolerance, int ordering) {
  if (a.nonZeros() == 0) return 0;
  a.makeCompressed();
  cholmod_common cc;
  cholmod_l_start(&cc);
  cholmod_sparse view{};
  view.nrow = static_cast<std::size_t>(a.rows());
  view.ncol = static_cast<std::size_t>(a.cols());
  view.nzmax = static_cast<std::size_t>(a.nonZeros());
  view.p = a.outerIndexPtr();
  view.i = a.innerIndexPtr();
  view.x = a.valuePtr();
  view.stype = 0;
  view.itype = CHOLMOD_LONG;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  view.sorted = 1;
  view.packed = 1;
  cholmod_sparse* r = nullptr;
  Long* e = nullptr;
  // [R, E] = qr(A) with Q discarded: only the rank is wanted.
  const Long rank = SuiteSparseQR<double>(ordering, tolerance, 0, &view, &r, &e, &cc);
  const int status = cc.status;
  if (r) cholmod_l_free_sparse(&r, &cc);
  if (e) cholmod_l_free(view.ncol, sizeof(Long), e, &cc);
  cholmod_l_finish(&cc);
  if (rank < 0 || status < CHOLMOD_OK) throw std::runtime_error("indeterminacy: SuiteSparseQR failed (out of memory?)");
  return rank;
}

template <int D>
EquilibriumMatrix equilibrium_matrix(const state::System<D>& s, const sem::ContactNetwork<D>& given) {
  constexpr int R = kRotationDofs<D>;
  sem::ContactNetwork<D> net = given;
  const std::size_t n = s.particles.size();
  bool frictional = s.contact.friction_coefficient > 0.0;
  for (double mu : net.friction) frictional = frictional || mu > 0.0;

  // Rattlers of the contacts that are not open, by the rule of analysis::coordination.
  const int minimum = frictional ? 2 : D + 1;
  std::vector<bool> active(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) active[c] = net.status[c] != sem::ContactStatus::open;
  std::vector<int> count(n);
  for (bool changed = true; changed;) {
    changed = false;
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (!active[c] || !net.in_network[net.grain_i[c]]) continue;
      if (net.is_wall(c)) {
        ++count[net.grain_i[c]];
      } else if (net.in_network[net.grain_j[c]]) {
        ++count[net.grain_i[c]];
        ++count[net.grain_j[c]];
      }
    }
    for (std::size_t g = 0; g < n; ++g)
      if (net.in_network[g] && count[g] < minimum) {
        net.in_network[g] = false;
        changed = true;
      }
  }
  sem::NetworkOptions layout;
  layout.pin_translation = !s.cell.any_walls();  // a fully periodic packing: its rigid translation
  sem::number_dofs(s, net, layout);

  EquilibriumMatrix out;
  double mean_radius = 0.0;
  for (std::size_t g = 0; g < n; ++g)
    if (net.in_network[g]) {
      mean_radius += s.particles.radius[g];
      ++out.grains;
    }
  mean_radius = out.grains ? mean_radius / static_cast<double>(out.grains) : 1.0;

  // Stress-controlled periodic axes: one more equation each, sum_c F_a l_a = V sigma_aa.
  std::array<int, D> cell_row{};
  int rows = net.dofs.size;
  for (int a = 0; a < D; ++a)
    cell_row[a] = !s.cell.walled(a) && s.cell.driver[a].control == geometry::AxisControl::stress ? rows++ : -1;

  std::vector<Eigen::Triplet<double, Long>> entries;
  entries.reserve(net.size() * D * 2 * (D + R + 1));
  Long column = 0;
  auto add_column = [&](const Vec<D>& f, const sem::ContactTerms<D>& terms, const sem::ContactGeometry<D>& g, bool pair) {
    for (int k = 0; k < terms.count; ++k) {
      double value = terms.coefficient[k].dot(f);
      if (terms.is_rotation[k]) value /= mean_radius;
      if (value != 0.0) entries.emplace_back(column, terms.dof[k], value);
    }
    if (pair)
      for (int a = 0; a < D; ++a)
        if (cell_row[a] >= 0 && f[a] * g.branch[a] != 0.0)
          entries.emplace_back(column, cell_row[a], f[a] * g.branch[a] / (2.0 * mean_radius));
    ++column;
  };
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (!active[c] || !net.in_network[net.grain_i[c]]) continue;
    const bool pair = !net.is_wall(c);
    if (pair && !net.in_network[net.grain_j[c]]) continue;
    const sem::ContactGeometry<D> g = sem::contact_geometry(s, net, c);
    const sem::ContactTerms<D> terms = sem::contact_terms(net, c, g);
    ++out.contacts;
    if (net.status[c] == sem::ContactStatus::sliding) {
      ++out.sliding;
      // F = F_N (n + mu t_slide): the tangential force follows the normal one.
      Vec<D> slide = Vec<D>::Zero();
      if constexpr (D == 2) {
        slide = net.slide_sign[c] * tangent(g.normal);
      } else {
        const Vec<D> ft = net.tangential_force_3d[c] - net.tangential_force_3d[c].dot(g.normal) * g.normal;
        if (ft.norm() > 0.0) slide = ft.normalized();
      }
      add_column(g.normal + net.friction[c] * slide, terms, g, pair);
    } else {
      // Sticking: every tangential component is an unknown (a frictionless contact always slides).
      add_column(g.normal, terms, g, pair);
      if constexpr (D == 2) {
        add_column(tangent(g.normal), terms, g, pair);
      } else {
        for (const Vec<3>& t : tangent_basis(g.normal)) add_column(t, terms, g, pair);
      }
    }
  }
  out.transpose.resize(column, rows);
  out.transpose.setFromTriplets(entries.begin(), entries.end());
  out.transpose.makeCompressed();
  out.dofs = rows - (frictional ? 0 : static_cast<long long>(R) * out.grains);
  return out;
}

template <int D>
Indeterminacy indeterminacy(const state::System<D>& s, const sem::ContactNetwork<D>& network,
                            const IndeterminacyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  EquilibriumMatrix h = equilibrium_matrix(s, network);
  Indeterminacy out;
  // Fill-reducing ordering: SuiteSparseQR's default (COLAMD) in 2D; METIS on H H^T in 3D, 4 times
  // faster there (4000 beads: 65 s against 290 s on a loaded machine).
  out.rank = sparse_rank(h.transpose, options.rank_tolerance, D == 2 ? SPQR_ORDERING_DEFAULT : SPQR_ORDERING_METIS);
  out.unknowns = h.transpose.rows();
  out.dofs = h.dofs;
  out.degree = out.unknowns - out.rank;
  out.mechanisms = out.dofs - out.rank;
  out.contacts = h.contacts;
  out.sliding = h.sliding;
  out.grains = h.grains;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

template <int D>
Indeterminacy indeterminacy(const state::System<D>& s, const IndeterminacyOptions& options) {
  sem::NetworkOptions build;
  build.force_tolerance = options.force_tolerance;
  return indeterminacy(s, sem::build_network(s, build), options);
}

template EquilibriumMatrix equilibrium_matrix(const state::System<2>&, const sem::ContactNetwork<2>&);
template EquilibriumMatrix equilibrium_matrix(const state::System<3>&, const sem::ContactNetwork<3>&);
template Indeterminacy indeterminacy(const state::System<2>&, const IndeterminacyOptions&);
template Indeterminacy indeterminacy(const state::System<3>&, const IndeterminacyOptions&);
template Indeterminacy indeterminacy(const state::System<2>&, const sem::ContactNetwork<2>&, const IndeterminacyOptions&);
template Indeterminacy indeterminacy(const state::System<3>&, const sem::ContactNetwork<3>&, const IndeterminacyOptions&);

}  // namespace staircase::limit
