// Fabric and contact bookkeeping of the state columns (theory 13.2) on hand-built configurations:
// the triangular lattice is isotropic (F = I/2), a vertical column of disks between walls has all
// its contacts along the axis (F_yy = 1, a = 2), the simple cubic lattice has F = I/3; a contact
// that stops carrying force is counted as opened.
#include <gtest/gtest.h>

#include <algorithm>

#include "square_lattice.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/state_columns.hpp"
#include "triangular_lattice.hpp"

namespace staircase {
namespace {

contact::ContactModel linear_model() {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{100.0, 50.0};
  model.friction_coefficient = 0.3;
  return model;
}

TEST(StateColumns, TriangularLatticeFabricIsIsotropic) {
  auto s = scenarios::triangular_lattice({6, 6, 0.5, 1e-6, 1.0}, linear_model());
  dynamics::prepare(s);
  const auto f = experiment::contact_fabric(s);
  EXPECT_EQ(f.contacts, 3u * 36u);
  EXPECT_NEAR(f.tensor(0, 0), 0.5, 1e-9);
  EXPECT_NEAR(f.tensor(1, 1), 0.5, 1e-9);
  EXPECT_NEAR(f.tensor(0, 1), 0.0, 1e-9);
  EXPECT_NEAR(f.anisotropy, 0.0, 1e-9);
}

TEST(StateColumns, VerticalColumnIsFullyAnisotropic) {
  state::System<2> s;
  const double r = 0.5, h = 0.01;
  s.cell.h = Mat<2>::Identity();
  s.cell.h(0, 0) = 4.0;
  s.cell.h(1, 1) = 2 * (r - h) + 2 * (2 * r - h);  // the top disk presses the upper wall by h too
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  for (int k = 0; k < 3; ++k) s.particles.add(Vec<2>(2.0, r - h + k * (2 * r - h)), r, 1.0);
  s.contact = linear_model();
  s.neighbors.skin = 0.1;
  s.time_step = 1e-3;
  dynamics::prepare(s);
  const auto f = experiment::contact_fabric(s);
  EXPECT_EQ(f.contacts, 2u);
  EXPECT_NEAR(f.tensor(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(f.anisotropy, 2.0, 1e-12);
}

TEST(StateColumns, SimpleCubicFabricAndOpenedContacts) {
  auto s = scenarios::square_lattice<3>({3, 0.5, 0.01, 1.0, 0.0, false}, linear_model());
  dynamics::prepare(s);
  const auto f = experiment::contact_fabric(s);
  EXPECT_EQ(f.contacts, 81u);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.tensor(a, a), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(f.anisotropy, 0.0, 1e-12);

  experiment::StateColumns<3> columns(false);
  columns.start(s);
  const auto names = columns.names();
  auto at = [&](const std::vector<double>& v, const std::string& name) {
    return v[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin())];
  };
  analysis::StateMeasures<3> m;
  auto row = columns.values(s, m);
  EXPECT_EQ(at(row, "contacts_opened"), 0.0);
  EXPECT_EQ(at(row, "contacts_created"), 0.0);
  s.pairs.history.normal_force[0] = 0.0;  // as if the pair had separated
  s.pairs.history.normal_force[5] = 0.0;
  row = columns.values(s, m);
  EXPECT_EQ(at(row, "contacts_opened"), 2.0);
  EXPECT_EQ(at(row, "contacts_created"), 0.0);
  // Restored from its checkpoint form, the reference counts the same.
  experiment::StateColumns<3> resumed(false);
  resumed.restore(columns.save());
  EXPECT_EQ(at(resumed.values(s, m), "contacts_opened"), 2.0);
}

}  // namespace
}  // namespace staircase
