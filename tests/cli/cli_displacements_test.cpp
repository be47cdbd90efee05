// `staircase displacements` end to end: two saved states of a lattice, the second compressed
// affinely with one grain moved, give a non-affine field that is that grain's move alone; two
// samples of different grains are refused (exit 2, nothing written).
#include <cmath>

#include "cli_harness.hpp"
#include "square_lattice.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::cli::testing {
namespace {

class CliDisplacements : public CliTest {};

state::System<2> lattice(int n) {
  contact::ContactModel model;
  model.elastic = contact::LinearSpring{100.0, 50.0};
  model.friction_coefficient = 0.3;
  auto s = scenarios::square_lattice<2>({n, 0.5, 0.01, 1.0, 0.0, true}, model);
  dynamics::prepare(s);
  return s;
}

TEST_F(CliDisplacements, NonAffinePartIsTheMovedGrain) {
  auto from = lattice(6);
  io::save_sample(*this / "from.sample", from);
  auto to = from;
  for (int a = 0; a < 2; ++a) {
    to.cell.h(a, a) *= 0.99;
    for (std::size_t k = 0; k < to.particles.size(); ++k) to.particles.x[a][k] *= 0.99;
  }
  to.particles.x[0][14] += 0.05;
  dynamics::prepare(to);
  io::save_sample(*this / "to.sample", to);
  const auto r = cli({"displacements", "from.sample", "to.sample", "--out", "moves"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = summary("moves");
  EXPECT_EQ(s.at("grains").get<int>(), 36);
  EXPECT_NEAR(s.at("rms_non_affine").get<double>(), 0.05 / 6.0, 1e-12);  // one grain of 36
  EXPECT_NEAR(s.at("deformation_gradient")[0].get<double>(), 0.99, 1e-12);
  EXPECT_TRUE(s.contains("correlation_length"));
  const std::string vtp = read_text(dir() / "moves" / "displacements.vtp");
  EXPECT_NE(vtp.find("Name=\"non_affine_displacement\""), std::string::npos);
  const std::string csv = read_text(dir() / "moves" / "correlation.csv");
  EXPECT_EQ(csv.rfind("r,correlation,pairs\n", 0), 0u);
}

TEST_F(CliDisplacements, DifferentGrainsAreRefused) {
  io::save_sample(*this / "a.sample", lattice(4));
  io::save_sample(*this / "b.sample", lattice(5));
  EXPECT_BAD_INPUT(cli({"displacements", "a.sample", "b.sample", "--out", "moves"}), dir() / "moves", "16 and 25 grains");
  EXPECT_BAD_INPUT(cli({"displacements", "a.sample", "missing.sample", "--out", "moves"}), dir() / "moves",
                   "missing.sample");
}

}  // namespace
}  // namespace staircase::cli::testing
