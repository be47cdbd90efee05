// The point of the 3D preparation routes (theory 9.4): states A and C of the same beads at the
// same pressure reach nearly the same solid fraction with clearly different coordinations, and D is
// looser. About 3 minutes on 2 cores (1000 beads each), hence the `slow` label.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "staircase/analysis/coordination.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/prep/protocol.hpp"

namespace staircase {
namespace {

struct GlassState {
  double phi = 0.0;
  double z_star = 0.0;
  double rattlers = 0.0;
};

GlassState prepare_state(const std::string& state) {
  const auto config = io::Config::from_file(std::string(STAIRCASE_SOURCE_DIR) + "/examples/prepare-3d-" + state + ".toml",
                                            {"sample.n=1000", "sample.seed=5"});
  auto s = experiment::build_system<3>(config);
  const auto def = experiment::protocol_from<3>(config, s);
  const auto outcome = prep::run_protocol<3>(s, def);
  EXPECT_TRUE(outcome.converged) << state << ": " << outcome.reason;
  const auto c = analysis::coordination(s);
  return {analysis::solid_fraction(s), c.z_star, c.rattler_fraction};
}

TEST(GlassStates, AAndCDifferInCoordinationAtNearlyTheSameDensity) {
  const GlassState a = prepare_state("A");
  const GlassState c = prepare_state("C");
  const GlassState d = prepare_state("D");
  // A: close to random close packing, well coordinated (Agnolin & Roux 2007: phi 0.637, z* near 6).
  EXPECT_NEAR(a.phi, 0.637, 0.01);
  EXPECT_GT(a.z_star, 5.6);
  // C: as dense (within 1 %), far fewer contacts and many more rattlers.
  EXPECT_NEAR(c.phi, a.phi, 0.01);
  EXPECT_LT(c.z_star, a.z_star - 1.0);
  EXPECT_GT(c.rattlers, 3.0 * a.rattlers);
  // D: loose.
  EXPECT_LT(d.phi, a.phi - 0.03);
  EXPECT_LT(d.z_star, a.z_star - 0.8);
}

}  // namespace
}  // namespace staircase
