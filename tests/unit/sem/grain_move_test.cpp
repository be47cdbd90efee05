// The measure behind the SEM's local-mechanism criterion (q1 reason "diverging increments: grain G
// moves X times as much as the axial wall"): the largest displacement of a grain in a DOF vector,
// a translation component or the rim displacement R |theta| of a rotation.
#include <gtest/gtest.h>

#include "staircase/sem/contact_network.hpp"

namespace staircase {
namespace {

// Three grains: the first with its translation pinned (as in a periodic packing), then two with all
// their DOFs, then a mobile wall.
sem::DofLayout<2> three_grains() {
  sem::DofLayout<2> dofs;
  dofs.translation = {-1, 1, 4};
  dofs.rotation = {0, 3, 6};
  dofs.wall = {-1, 7};
  dofs.size = 8;
  return dofs;
}

TEST(LargestGrainMove, RotationCountsAtTheRim) {
  const auto dofs = three_grains();
  const std::vector<double> radius = {1.0, 0.5, 2.0};
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.size);
  u[1] = 0.3;    // grain 1 moves 0.3 along x
  u[6] = -0.2;   // grain 2 turns by 0.2: its rim moves 0.4
  u[7] = 10.0;   // the wall is not a grain
  const auto move = sem::largest_grain_move(dofs, radius, u);
  EXPECT_EQ(move.grain, 2u);
  EXPECT_NEAR(move.size, 0.4, 1e-15);
}

TEST(LargestGrainMove, PinnedTranslationsAndRotationsOfSmallGrains) {
  const auto dofs = three_grains();
  const std::vector<double> radius = {1.0, 0.5, 2.0};
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.size);
  u[0] = 0.25;  // grain 0 turns: rim 0.25
  u[3] = 0.6;   // grain 1 turns: rim 0.3, the largest
  u[5] = -0.29; // grain 2 moves 0.29 along y
  const auto move = sem::largest_grain_move(dofs, radius, u);
  EXPECT_EQ(move.grain, 1u);
  EXPECT_NEAR(move.size, 0.3, 1e-15);
}

TEST(LargestGrainMove, RattlersHaveNoDofs) {
  sem::DofLayout<2> dofs = three_grains();
  dofs.translation[2] = -1;  // grain 2 a rattler: no DOF at all
  dofs.rotation[2] = -1;
  const std::vector<double> radius = {1.0, 0.5, 2.0};
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.size);
  u[6] = 5.0;  // whatever sits there is not grain 2's
  u[2] = 0.1;
  const auto move = sem::largest_grain_move(dofs, radius, u);
  EXPECT_EQ(move.grain, 1u);
  EXPECT_NEAR(move.size, 0.1, 1e-15);
}

}  // namespace
}  // namespace staircase
