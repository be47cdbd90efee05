// Elastic moduli by static condensation of the stiffness matrix (theory 10.4) against closed forms:
// the triangular lattice of equal disks, B = (sqrt 3/2) K_N and G = (sqrt 3/4)(K_N + K_T) (2D), and
// the simple cubic lattice of equal spheres, C11 = K_N / a, C12 = 0, C44 = K_T / (2 a) (3D).
#include <gtest/gtest.h>

#include <cmath>

#include "square_lattice.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/sem/elastic_moduli.hpp"
#include "triangular_lattice.hpp"

namespace staircase {
namespace {

contact::ContactModel linear_model(double kn, double kt) {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{kn, kt};
  model.friction_coefficient = 0.3;
  return model;
}

TEST(ElasticModuli, TriangularLatticeMatchesTheClosedForm) {
  const double kn = 2.0, kt = 0.7;
  auto s = scenarios::triangular_lattice({8, 6, 0.5, 1e-9, 1.0}, linear_model(kn, kt));
  dynamics::prepare(s);
  const auto m = sem::elastic_moduli(s);
  EXPECT_EQ(m.contacts, 3u * 48u);
  const double bulk = 0.5 * std::sqrt(3.0) * kn, shear = 0.25 * std::sqrt(3.0) * (kn + kt);
  EXPECT_NEAR(m.bulk_modulus / bulk, 1.0, 1e-10);
  EXPECT_NEAR(m.shear_modulus / shear, 1.0, 1e-10);
  EXPECT_NEAR(m.deviatoric_shear_modulus / shear, 1.0, 1e-10);
  EXPECT_NEAR(m.stiffness(0, 0) / (bulk + shear), 1.0, 1e-10);
  EXPECT_NEAR(m.stiffness(0, 1) / (bulk - shear), 1.0, 1e-10);
  EXPECT_NEAR(m.stiffness(0, 2) / bulk, 0.0, 1e-10);
  // Isotropic in 2D: E = 4 B G / (B + G) under biaxial loading at constant lateral stress.
  EXPECT_NEAR(m.young_modulus / (4.0 * bulk * shear / (bulk + shear)), 1.0, 1e-10);
}

TEST(ElasticModuli, SimpleCubicLatticeMatchesTheClosedForm) {
  const double kn = 3.0, kt = 1.1, radius = 0.5, overlap = 1e-9;
  auto s = scenarios::square_lattice<3>({4, radius, overlap, 1.0, 0.0, false}, linear_model(kn, kt));
  dynamics::prepare(s);
  const auto m = sem::elastic_moduli(s);
  const double a = 2.0 * radius - overlap;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m.stiffness(k, k) * a / kn, 1.0, 1e-10);
    EXPECT_NEAR(m.stiffness(k + 3, k + 3) * 2.0 * a / kt, 1.0, 1e-10);
    for (int l = 0; l < 6; ++l) {
      if (l != k && l != k + 3 && !(k == l - 3)) {
        EXPECT_NEAR(m.stiffness(k, l) * a / kn, 0.0, 1e-10) << k << "," << l;
      }
    }
  }
  EXPECT_NEAR(m.bulk_modulus * 3.0 * a / kn, 1.0, 1e-10);
  EXPECT_NEAR(m.young_modulus * a / kn, 1.0, 1e-10);  // no lateral coupling: E = C11
  EXPECT_NEAR(m.poisson_ratio, 0.0, 1e-10);
}

// A floppy network is reported, never answered with a number.
TEST(ElasticModuli, FrictionlessSquareLatticeHasFloppyModes) {
  auto model = linear_model(1.0, 0.0);
  model.friction_coefficient = 0.0;
  auto s = scenarios::square_lattice<2>({4, 0.5, 1e-6, 1.0, 0.0, false}, model);
  dynamics::prepare(s);
  EXPECT_THROW(sem::elastic_moduli(s), std::runtime_error);
}

}  // namespace
}  // namespace staircase
