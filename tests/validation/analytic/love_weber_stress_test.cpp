// theory 8.1, Love-Weber stress sigma = (1/V) [sum_contacts F (x) l + sum_grains m dv (x) dv] of lattices
// whose contact forces are known in closed form. Equal grains of radius R on a square (simple cubic)
// lattice of spacing 2R - h in a periodic cell: every grain has 2d contacts of normal force F_N(h);
// each contact along axis k contributes F_N (2R - h) to V sigma_kk and the cell volume per grain is
// (2R - h)^d, so
//   sigma_kk = F_N(h) / (2R - h)^(d-1)   (2D, linear: K_N h / (2R - h)),   sigma_kl = 0 (k != l).
// Framed by walls instead, sigma_kk must equal the wall stress (force on the mobile wall over its
// face) exactly, the wall contacts having the lever from the grain's centre to the wall.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "square_lattice.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

void report(const std::string& what, double measured, double expected) {
  std::printf("  [closed form] %-44s measured %-14.9g expected %-14.9g rel. error %+.2e\n", what.c_str(), measured,
              expected, measured / expected - 1.0);
}

template <int D>
void expect_isotropic(const Mat<D>& sigma, double expected, const std::string& label) {
  for (int a = 0; a < D; ++a) {
    report(label + ", sigma_" + std::to_string(a) + std::to_string(a), sigma(a, a), expected);
    EXPECT_NEAR(sigma(a, a) / expected, 1.0, 1e-12) << label << ", axis " << a;
    for (int b = 0; b < D; ++b) {
      if (a != b) {
        EXPECT_NEAR(sigma(a, b), 0.0, 1e-12 * expected) << label;
      }
    }
  }
}

}  // namespace

TEST(LoveWeber, CompressedSquareLatticeOfDisksGivesKnHOverTwoRMinusH) {
  const double k_n = 1e3, radius = 0.5, overlap = 0.01;
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{k_n, 0.5 * k_n};
  model.friction_coefficient = 0.3;
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 4;
  def.radius = radius;
  def.overlap = overlap;
  auto s = scenarios::square_lattice<2>(def, model);
  dynamics::prepare(s);
  expect_isotropic<2>(dynamics::love_weber_stress(s), k_n * overlap / (2.0 * radius - overlap), "2D square, linear");
  // Periodic axes report the Love-Weber stress.
  const Vec<2> axis = dynamics::axis_stress(s);
  EXPECT_NEAR(axis[0] / (k_n * overlap / (2.0 * radius - overlap)), 1.0, 1e-12);
}

TEST(LoveWeber, CompressedSimpleCubicLatticeGivesNormalForceOverSpacingSquared) {
  const double radius = 0.5, overlap = 0.004;
  for (int law = 0; law < 2; ++law) {
    contact::ContactModel model;
    double f_n;
    if (law == 0) {
      model.elastic = contact::LinearSpring{1e3, 500.0};
      f_n = 1e3 * overlap;
    } else {
      const double young = 1e6, poisson = 0.3;
      model.elastic = contact::HertzMindlin{young, poisson};
      // F_N = (4/3) E* sqrt(R*) h^(3/2), E* = E / (2 (1 - nu^2)), R* = R/2 (theory 4.2).
      f_n = 4.0 / 3.0 * young / (2.0 * (1.0 - poisson * poisson)) * std::sqrt(0.5 * radius) * std::pow(overlap, 1.5);
    }
    scenarios::SquareLatticeDef def;
    def.cells_per_side = 3;
    def.radius = radius;
    def.overlap = overlap;
    auto s = scenarios::square_lattice<3>(def, model);
    dynamics::prepare(s);
    const double spacing = 2.0 * radius - overlap;
    expect_isotropic<3>(dynamics::love_weber_stress(s), f_n / (spacing * spacing),
                        law == 0 ? "3D simple cubic, linear" : "3D simple cubic, Hertz");
  }
}

TEST(LoveWeber, KineticTermAddsMassVelocityDyadsOverVolume) {
  // Velocities u (+-1, +-2, +-0.5) with signs alternating from grain to grain: the contact part is
  // unchanged (no damping, and prepare does not advance the springs), the kinetic part is
  // sum m v (x) v / V, off-diagonal terms included.
  const double k_n = 1e3, radius = 0.5, overlap = 0.01, u = 0.3;
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{k_n, 0.5 * k_n};
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 4;
  def.radius = radius;
  def.overlap = overlap;
  auto s = scenarios::square_lattice<3>(def, model);
  Mat<3> expected_kinetic = Mat<3>::Zero();
  for (std::size_t g = 0; g < s.particles.size(); ++g) {
    const Vec<3> x = s.particles.position(g);
    const double sx = std::fmod(std::floor(x[0] / (2.0 * radius - overlap)), 2.0) == 0.0 ? 1.0 : -1.0;
    const double sy = std::fmod(std::floor(x[1] / (2.0 * radius - overlap)), 2.0) == 0.0 ? 1.0 : -1.0;
    const Vec<3> v(u * sx, 2.0 * u * sy, 0.5 * u * sx * sy);
    s.particles.set_velocity(g, v);
    expected_kinetic += s.particles.mass[g] * v * v.transpose();
  }
  expected_kinetic /= s.cell.volume();
  dynamics::prepare(s);
  const double spacing = 2.0 * radius - overlap;
  const Mat<3> contact_part = Mat<3>::Identity() * (k_n * overlap / (spacing * spacing));
  const Mat<3> sigma = dynamics::love_weber_stress(s);
  EXPECT_LT((sigma - contact_part - expected_kinetic).norm(), 1e-12 * contact_part.norm());
  EXPECT_GT(expected_kinetic.norm(), 1e-3 * contact_part.norm()) << "the kinetic term must be visible";
  report("3D kinetic term, sigma_yy", sigma(1, 1), contact_part(1, 1) + expected_kinetic(1, 1));
}

TEST(LoveWeber, LatticeBetweenWallsMatchesTheWallStress) {
  // Disks (spheres) touching each other and the walls with the same overlap h. The mobile wall of
  // axis k carries n^(d-1) K_N h over its face L^(d-1): sigma_kk = n^(d-1) K_N h / L^(d-1), and the
  // Love-Weber sum must give the same number, the lever of a wall contact being the distance from the
  // grain's centre to the wall (R - h), so that the branch vectors of a row add up to L.
  const double k_n = 1e3, radius = 0.5, overlap = 0.01;
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{k_n, 0.5 * k_n};
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 4;
  def.radius = radius;
  def.overlap = overlap;
  def.walls = true;
  {
    auto s = scenarios::square_lattice<2>(def, model);
    dynamics::prepare(s);
    const double length = s.cell.h(0, 0);
    const double wall_stress = 4.0 * k_n * overlap / length;
    const Vec<2> axis = dynamics::axis_stress(s);
    EXPECT_NEAR(axis[0] / wall_stress, 1.0, 1e-12);
    expect_isotropic<2>(dynamics::love_weber_stress(s), wall_stress, "2D square between walls");
  }
  {
    auto s = scenarios::square_lattice<3>(def, model);
    dynamics::prepare(s);
    const double length = s.cell.h(0, 0);
    const double wall_stress = 16.0 * k_n * overlap / (length * length);
    expect_isotropic<3>(dynamics::love_weber_stress(s), wall_stress, "3D cubic between walls");
  }
}
