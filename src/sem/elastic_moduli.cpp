#include "staircase/sem/elastic_moduli.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase::sem {
namespace {

// Moduli from the Voigt stiffness C; normal components first (d of them), then shears if periodic.
template <int D>
void derive_moduli(ElasticModuli& m) {
  const Eigen::MatrixXd& c = m.stiffness;
  double normal_sum = 0.0, diagonal = 0.0, off_diagonal = 0.0;
  for (int k = 0; k < D; ++k)
    for (int l = 0; l < D; ++l) {
      normal_sum += c(k, l);
      (k == l ? diagonal : off_diagonal) += c(k, l);
    }
  m.bulk_modulus = normal_sum / (D * D);
  m.deviatoric_shear_modulus = 0.5 * (diagonal / D - off_diagonal / (D * (D - 1)));
  if (m.periodic) {
    double shear = 0.0;
    for (int k = D; k < c.rows(); ++k) shear += c(k, k);
    m.shear_modulus = shear / static_cast<double>(c.rows() - D);
  } else {
    m.shear_modulus = m.deviatoric_shear_modulus;
  }
  // The axial response with every other stress component held: the compliance's axial column.
  const Eigen::MatrixXd compliance = c.inverse();
  constexpr int axial = D - 1;
  m.young_modulus = 1.0 / compliance(axial, axial);
  m.poisson_ratio = -compliance(0, axial) / compliance(axial, axial);
}

}  // namespace

template <int D>
ElasticModuli elastic_moduli(const state::System<D>& original) {
  state::System<D> s = original;
  for (int k = 0; k < D; ++k)
    if (s.cell.walled(k)) s.cell.driver[k].control = geometry::AxisControl::stress;  // every wall is a DOF
  ElasticModuli m;
  m.periodic = !s.cell.any_walls();
  NetworkOptions options;
  options.strain_dofs = m.periodic;
  options.pin_translation = m.periodic;
  ContactNetwork<D> net = build_network(s, options);
  for (std::size_t c = 0; c < net.size(); ++c)
    net.status[c] = net.friction[c] > 0.0 ? ContactStatus::sticking : ContactStatus::sliding;
  StiffnessParts parts;
  parts.geometric = false;
  parts.load = false;
  const Eigen::SparseMatrix<double> k = assemble_stiffness(s, net, parts, Vec<D>(Vec<D>::Zero()));

  // Boundary DOFs e; grain DOFs u without the ones no spring holds (the spins of frictionless grains).
  std::vector<int> boundary;
  if (m.periodic) {
    for (int a = 0; a < DofLayout<D>::kStrainDofs; ++a) boundary.push_back(net.dofs.strain + a);
  } else {
    for (int a = 0; a < D; ++a)
      if (net.dofs.wall[a] >= 0) boundary.push_back(net.dofs.wall[a]);
  }
  if (boundary.empty()) throw std::runtime_error("elastic moduli: the sample has no boundary degree of freedom");
  const Eigen::VectorXd diagonal = k.diagonal();
  std::vector<int> role(net.dofs.size, -1);  // index among u (>= 0), -2 - index among e, -1 dropped
  for (std::size_t a = 0; a < boundary.size(); ++a) role[boundary[a]] = -2 - static_cast<int>(a);
  int nu = 0;
  for (int d = 0; d < net.dofs.size; ++d)
    if (role[d] == -1 && diagonal[d] > 0.0) role[d] = nu++;
  const int ne = static_cast<int>(boundary.size());
  std::vector<Eigen::Triplet<double>> uu;
  Eigen::MatrixXd ue = Eigen::MatrixXd::Zero(nu, ne), ee = Eigen::MatrixXd::Zero(ne, ne);
  for (int col = 0; col < k.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k, col); it; ++it) {
      const int r = role[it.row()], c = role[it.col()];
      if (r >= 0 && c >= 0) uu.emplace_back(r, c, it.value());
      else if (r >= 0 && c <= -2) ue(r, -2 - c) += it.value();
      else if (r <= -2 && c <= -2) ee(-2 - r, -2 - c) += it.value();
    }
  // Floppy modes that the boundary does not see (the counter-rotating "gears" of a bipartite lattice,
  // chains of spins) make K_uu singular without changing the condensed stiffness: a tiny
  // regularization keeps the factorization defined, and a mode that the boundary does see shows as a
  // condensed stiffness that is not positive definite, which is reported.
  double mean_diagonal = 0.0;
  for (int d = 0; d < net.dofs.size; ++d)
    if (role[d] >= 0) mean_diagonal += diagonal[d];
  mean_diagonal /= std::max(1, nu);
  for (int d = 0; d < nu; ++d) uu.emplace_back(d, d, 1e-12 * mean_diagonal);
  Eigen::SparseMatrix<double> kuu(nu, nu);
  kuu.setFromTriplets(uu.begin(), uu.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(kuu);
  std::size_t grains = 0;
  for (bool in : net.in_network) grains += in ? 1 : 0;
  const auto floppy = [&] {
    return std::runtime_error(fmt::format("elastic moduli: the network of {} grains and {} contacts has floppy modes "
                                          "that deform the cell (its condensed stiffness is singular)", grains, net.size()));
  };
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) throw floppy();
  const Eigen::MatrixXd condensed = ee - ue.transpose() * ldlt.solve(ue);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> spectrum(0.5 * (condensed + condensed.transpose()));
  if (!(spectrum.eigenvalues().minCoeff() > 1e-8 * spectrum.eigenvalues().cwiseAbs().maxCoeff())) throw floppy();

  const double volume = s.cell.volume();
  if (m.periodic) {
    m.stiffness = condensed / volume;
  } else {
    // Wall k moves by w_k = -eps_k H_k and carries the force sigma_k A_k = sigma_k V / H_k.
    if (ne != D) throw std::runtime_error("elastic moduli: a walled sample needs walls on every axis");
    m.stiffness = Eigen::MatrixXd(D, D);
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) m.stiffness(a, b) = condensed(a, b) * s.cell.h(a, a) * s.cell.h(b, b) / volume;
  }
  m.stiffness = 0.5 * (m.stiffness + m.stiffness.transpose()).eval();
  m.contacts = net.size();
  m.grains = grains;
  m.dofs = net.dofs.size;
  derive_moduli<D>(m);
  return m;
}

template ElasticModuli elastic_moduli(const state::System<2>&);
template ElasticModuli elastic_moduli(const state::System<3>&);

}  // namespace staircase::sem
