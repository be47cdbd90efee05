// The in-place assembly of the SEM path (sem/fixed_pattern_assembly.hpp) against assemble_stiffness
// on random walled packings: after the statuses changed (sticking, sliding on either face, open) and
// the grains moved, the matrix written on the pattern of the first build is assemble_stiffness's,
// entry by entry; a diagonal spring lands on its entry. And the terms for_each_contact_term reads
// are those of contact_terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/fixed_pattern_assembly.hpp"

#include "walled_box.hpp"

namespace staircase {
namespace {

struct Packing {
  state::System<2> system;
  sem::ContactNetwork<2> network;
};

Packing random_packing(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kSize = 6.0;
  auto s = scenarios::walled_box(kSize, kSize);
  for (auto& d : s.cell.driver) d.control = geometry::AxisControl::stress;
  for (int g = 0; g < 60; ++g)
    s.particles.add(Vec<2>(kSize * unit(rng), kSize * unit(rng)), 0.45 + 0.2 * unit(rng), 1.0);
  s.contact.elastic = contact::LinearSpring{100.0, 50.0};
  s.contact.friction_coefficient = 0.4;
  s.contact.wall_friction_coefficient = 0.3;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  Packing p{s, sem::build_network(s, options)};
  return p;
}

void randomize_statuses(sem::ContactNetwork<2>& net, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t c = 0; c < net.size(); ++c) {
    const double x = unit(rng);
    net.status[c] = x < 0.4 ? sem::ContactStatus::sticking : (x < 0.8 ? sem::ContactStatus::sliding : sem::ContactStatus::open);
    net.slide_sign[c] = unit(rng) < 0.5 ? 1.0 : -1.0;
    net.tangential_force[c] = (unit(rng) - 0.5) * 2.0;
  }
}

double largest_entry(const Eigen::SparseMatrix<double>& k) {
  double largest = 0.0;
  for (int j = 0; j < k.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k, j); it; ++it) largest = std::max(largest, std::abs(it.value()));
  return largest;
}

TEST(FixedPatternAssembly, EqualsTheAssembledStiffnessAfterStatusesAndPositionsChanged) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    Packing p = random_packing(rng);
    auto& s = p.system;
    auto& net = p.network;
    ASSERT_GT(net.size(), 40u);
    const sem::StiffnessParts parts;
    const Vec<2> stress(1.0, 1.5);
    sem::FixedPatternAssembly<2> assembly;
    assembly.build(s, net, parts, stress);  // the statuses of the packing, every contact closed
    for (int round = 0; round < 3; ++round) {
      randomize_statuses(net, rng);
      for (std::size_t g = 0; g < s.particles.size(); ++g)
        for (int a = 0; a < 2; ++a) s.particles.x[a][g] += 1e-3 * unit(rng);  // small moves: the contacts stay
      s.cell.h(1, 1) *= 1.0 + 1e-3 * unit(rng);
      const Eigen::SparseMatrix<double> expected = sem::assemble_stiffness(s, net, parts, stress);
      const Eigen::SparseMatrix<double>& k = assembly.assemble(s, net, parts, stress);
      ASSERT_EQ(k.rows(), expected.rows());
      const double scale = largest_entry(expected);
      ASSERT_GT(scale, 0.0);
      const Eigen::MatrixXd difference = Eigen::MatrixXd(k) - Eigen::MatrixXd(expected);
      EXPECT_LE(difference.cwiseAbs().maxCoeff(), 1e-15 * scale) << "trial " << trial << ", round " << round;
    }
    // The springs added on the diagonal last until the next assembly, which starts afresh.
    const int rot = net.dofs.rotation[net.grain_i[0]];
    const double plain = Eigen::MatrixXd(assembly.assemble(s, net, parts, stress))(rot, rot);
    ASSERT_TRUE(assembly.add_to_diagonal(rot, 7.5));
    EXPECT_EQ(Eigen::MatrixXd(assembly.assemble(s, net, parts, stress))(rot, rot), plain);
  }
}

TEST(FixedPatternAssembly, DiagonalSpringAddsToItsEntryOnly) {
  std::mt19937_64 rng(5);
  Packing p = random_packing(rng);
  const sem::StiffnessParts parts;
  const Vec<2> stress(1.0, 1.0);
  sem::FixedPatternAssembly<2> assembly;
  assembly.build(p.system, p.network, parts, stress);
  const Eigen::MatrixXd plain(assembly.assemble(p.system, p.network, parts, stress));
  const int dof = p.network.dofs.translation[p.network.grain_j[0]] + 1;
  const Eigen::SparseMatrix<double>& k = assembly.assemble(p.system, p.network, parts, stress);
  ASSERT_TRUE(assembly.add_to_diagonal(dof, 3.25));
  Eigen::MatrixXd difference = Eigen::MatrixXd(k) - plain;
  EXPECT_NEAR(difference(dof, dof), 3.25, 1e-12);
  difference(dof, dof) = 0.0;
  EXPECT_EQ(difference.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_FALSE(assembly.add_to_diagonal(static_cast<int>(plain.rows()), 1.0));  // no such DOF
}

// 3D, a periodic cell with its six strain DOFs (the 3D SEM path's layout): random overlapping
// spheres, random statuses and tangential forces, grains and cell moved, unequal applied stresses on
// the strains' load part. The in-place matrix is assemble_stiffness's entry by entry, and an entry
// outside the pattern is refused.
TEST(FixedPatternAssembly, EqualsTheAssembledStiffnessInAPeriodicCellWithStrainDofs) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  state::System<3> s;
  constexpr double kSize = 3.0;
  s.cell.h = Mat<3>::Identity() * kSize;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  for (int g = 0; g < 60; ++g)
    s.particles.add(Vec<3>(kSize * unit(rng), kSize * unit(rng), kSize * unit(rng)), 0.4 + 0.1 * unit(rng), 1.0);
  s.contact.elastic = contact::LinearSpring{100.0, 50.0};
  s.contact.friction_coefficient = 0.4;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  sem::NetworkOptions options;
  options.remove_rattlers = false;
  options.strain_dofs = true;
  options.shear_strain_dofs = false;
  sem::ContactNetwork<3> net = sem::build_network(s, options);
  ASSERT_GT(net.size(), 40u);
  ASSERT_GE(net.dofs.strain, 0);
  const sem::StiffnessParts parts;
  const Vec<3> stress(1.0, 1.0, 1.7);
  sem::FixedPatternAssembly<3> assembly;
  assembly.build(s, net, parts, stress);
  for (int round = 0; round < 3; ++round) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const double x = unit(rng);
      net.status[c] = x < 0.4 ? sem::ContactStatus::sticking : (x < 0.8 ? sem::ContactStatus::sliding : sem::ContactStatus::open);
      net.tangential_force_3d[c] = Vec<3>(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
    }
    for (std::size_t g = 0; g < s.particles.size(); ++g)
      for (int a = 0; a < 3; ++a) s.particles.x[a][g] += 1e-3 * (unit(rng) - 0.5);
    s.cell.h(2, 2) *= 1.0 + 1e-3 * (unit(rng) - 0.5);
    const Eigen::SparseMatrix<double> expected = sem::assemble_stiffness(s, net, parts, stress);
    const Eigen::SparseMatrix<double>& k = assembly.assemble(s, net, parts, stress);
    ASSERT_EQ(k.rows(), expected.rows());
    const double scale = largest_entry(expected);
    ASSERT_GT(scale, 0.0);
    const Eigen::MatrixXd difference = Eigen::MatrixXd(k) - Eigen::MatrixXd(expected);
    EXPECT_LE(difference.cwiseAbs().maxCoeff(), 1e-15 * scale) << "round " << round;
  }
  // A grain's translations and rotations meet in its contacts' blocks; two grains without a
  // contact between them do not, nor does a DOF that does not exist.
  const std::uint32_t a = net.grain_i[0];
  const int tr = net.dofs.translation[a], rot = net.dofs.rotation[a];
  EXPECT_TRUE(assembly.add_to_entry(tr + 1, rot + 2, 0.5));
  std::vector<bool> touches(s.particles.size(), false);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.grain_i[c] == a) touches[net.grain_j[c]] = true;
    if (net.grain_j[c] == a) touches[net.grain_i[c]] = true;
  }
  const auto apart = std::find(touches.begin() + 1 + a, touches.end(), false) - touches.begin();
  ASSERT_LT(static_cast<std::size_t>(apart), touches.size());
  EXPECT_FALSE(assembly.add_to_entry(tr, net.dofs.translation[apart], 1.0));
  EXPECT_FALSE(assembly.add_to_entry(tr, net.dofs.size, 1.0));
}

TEST(ContactTerms, ForEachContactTermReadsTheTermsOfContactTerms) {
  std::mt19937_64 rng(3);
  Packing p = random_packing(rng);
  std::size_t walls = 0;
  for (std::size_t c = 0; c < p.network.size(); ++c) {
    const auto g = sem::contact_geometry(p.system, p.network, c);
    const auto terms = sem::contact_terms(p.network, c, g);
    walls += p.network.is_wall(c) ? 1 : 0;
    int count = 0;
    sem::for_each_contact_term(p.network, c, g, [&](int dof, const Vec<2>& coefficient) {
      ASSERT_LT(count, terms.count);
      EXPECT_EQ(dof, terms.dof[count]);
      EXPECT_EQ(coefficient[0], terms.coefficient[count][0]);
      EXPECT_EQ(coefficient[1], terms.coefficient[count][1]);
      ++count;
    });
    EXPECT_EQ(count, terms.count);
  }
  EXPECT_GT(walls, 0u);  // grain-wall contacts were compared too
}

}  // namespace
}  // namespace staircase
