// neighbor::VerletList: the candidate list is complete (every pair with a gap below the skin, with
// the nearest image), sorted by (i, j), keeps each surviving pair's history across rebuilds, honours
// freeze() (no contact creation, theory 6), and asks for a rebuild once a grain has moved by more than
// half the skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <set>
#include <tuple>

#include "random_gas.hpp"
#include "test_seed.hpp"
#include "square_lattice.hpp"
#include "staircase/dynamics/integrator.hpp"

using namespace staircase;
using scenarios::test_seed;

namespace {

// A dense-ish gas (solid fraction 0.3) so that many pairs are within the skin.
template <int D>
state::System<D> gas(std::uint64_t seed, int grains, double solid_fraction = 0.3) {
  scenarios::RandomGasDef def;
  def.grains = grains;
  def.diameter_min = 0.7;
  def.diameter_max = 1.0;
  def.solid_fraction = solid_fraction;
  def.skin = 0.2;
  def.seed = seed;
  const contact::ContactModel model = scenarios::soft_springs();
  return scenarios::random_gas_periodic<D>(def, model);
}

// All pairs (i < j) whose gap to the nearest image is below the skin, by brute force.
template <int D>
std::set<std::tuple<std::uint32_t, std::uint32_t>> brute_force_pairs(const state::System<D>& s) {
  std::set<std::tuple<std::uint32_t, std::uint32_t>> out;
  const auto& p = s.particles;
  const Mat<D> inv = s.cell.h.inverse();
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      Vec<D> ds = inv * (p.position(j) - p.position(i));
      for (int a = 0; a < D; ++a) ds[a] -= std::round(ds[a]);
      const double reach = p.radius[i] + p.radius[j] + s.neighbors.skin;
      if ((s.cell.h * ds).squaredNorm() < reach * reach) out.emplace(i, j);
    }
  return out;
}

template <int D>
void check_complete_and_sorted(std::uint64_t seed) {
  auto s = gas<D>(seed, 300);
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  ASSERT_GT(s.pairs.size(), 100u);
  // Two groups: touching pairs in (i, j) order, then idle pairs by gap at the build, ties in (i, j) order.
  const std::size_t active = s.pairs.active;
  for (std::size_t k = 1; k < active; ++k) EXPECT_LT(s.pairs.key(k - 1), s.pairs.key(k)) << "at " << k;
  for (std::size_t k = active + 1; k < s.pairs.size(); ++k) {
    EXPECT_LE(s.pairs.gap_at_build[k - 1], s.pairs.gap_at_build[k]) << "at " << k;
    if (s.pairs.gap_at_build[k - 1] == s.pairs.gap_at_build[k]) {
      EXPECT_LT(s.pairs.key(k - 1), s.pairs.key(k));
    }
  }
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const Vec<D> l = s.particles.position(s.pairs.j[k]) - s.particles.position(s.pairs.i[k]) +
                     s.cell.h * s.pairs.image_vector(k);
    const double gap = l.norm() - s.pairs.contact_distance[k];
    if (k < active) {
      EXPECT_LT(gap, 0.0) << "active pair " << k << " does not touch";
    } else {
      EXPECT_NEAR(s.pairs.gap_at_build[k], gap, 1e-12) << "idle pair " << k;
    }
  }
  const auto order = s.pairs.key_order();
  for (std::size_t k = 1; k < order.size(); ++k) EXPECT_LT(s.pairs.key(order[k - 1]), s.pairs.key(order[k]));
  std::set<std::tuple<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    EXPECT_LT(s.pairs.i[k], s.pairs.j[k]);
    listed.emplace(s.pairs.i[k], s.pairs.j[k]);
    // The stored image is the nearest one: |s_j - s_i + image| <= 1/2 on every axis.
    const Vec<D> ds = s.cell.h.inverse() * (s.particles.position(s.pairs.j[k]) - s.particles.position(s.pairs.i[k]));
    for (int a = 0; a < D; ++a) EXPECT_LE(std::abs(ds[a] + s.pairs.image[a][k]), 0.5 + 1e-12);
  }
  EXPECT_EQ(listed, brute_force_pairs(s));
}

}  // namespace

TEST(VerletList, ListsEveryPairWithinSkinSortedByIJ2D) { check_complete_and_sorted<2>(test_seed(11)); }
TEST(VerletList, ListsEveryPairWithinSkinSortedByIJ3D) { check_complete_and_sorted<3>(test_seed(12)); }

TEST(VerletList, KeepsHistoryAcrossRebuilds) {
  auto s = gas<3>(test_seed(13), 300);
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  // Tag every pair's history with a value derived from its key.
  auto tag = [](std::uint64_t key) { return 1.0 + static_cast<double>(key % 9973); };
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    s.pairs.history.set_tangential(k, Vec<3>(tag(s.pairs.key(k)), -1.0, 2.0));
    s.pairs.history.normal_force[k] = tag(s.pairs.key(k));
    s.pairs.history.tangential_stiffness[k] = 3.0;
  }
  const auto before = s.pairs;
  // Move every grain a little (less than a skin): some pairs leave the list, others enter.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (std::size_t g = 0; g < s.particles.size(); ++g)
    s.particles.set_position(g, s.particles.position(g) + Vec<3>(u(rng), u(rng), u(rng)));
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  std::size_t kept = 0, fresh = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const auto key = s.pairs.key(k);
    std::size_t o = 0;
    while (o < before.size() && before.key(o) != key) ++o;
    if (o < before.size() && k < s.pairs.active) {
      // A pair that touches at the new build keeps its spring.
      ++kept;
      EXPECT_EQ(s.pairs.history.tangential(k), before.history.tangential(o));
      EXPECT_EQ(s.pairs.history.normal_force[k], tag(key));
      EXPECT_EQ(s.pairs.history.tangential_stiffness[k], 3.0);
    } else {
      // New, or not touching at the build (idle: its next evaluation would clear it anyway).
      ++fresh;
      EXPECT_EQ(s.pairs.history.tangential(k), Vec<3>::Zero());
      EXPECT_EQ(s.pairs.history.normal_force[k], 0.0);
    }
  }
  EXPECT_GT(kept, 20u) << "enough touching pairs survive the move for the check to mean something";
  EXPECT_GT(fresh, 0u) << "the move should bring some new pairs within the skin";
}

TEST(VerletList, FreezeRestrictsCandidatesToContactsTouchingThen) {
  // A compressed square lattice: every neighbour pair touches. Freeze, then push a grain towards a
  // diagonal neighbour it does not touch: after a rebuild the new pair is not a candidate, those
  // touching at freeze() and still within the skin are; unfreeze brings the new pair in.
  const contact::ContactModel model = scenarios::soft_springs();
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 4;
  def.overlap = 0.01;
  def.skin = 0.05;
  auto s = scenarios::square_lattice<2>(def, model);
  dynamics::prepare(s);
  const std::size_t touching = s.pairs.size();
  EXPECT_EQ(touching, 32u);  // 2 per grain in a periodic 4 x 4 lattice
  s.neighbors.freeze(s.pairs, s.wall_contacts);
  EXPECT_TRUE(s.neighbors.frozen());
  const auto frozen_pairs = s.pairs;
  // Grain 5 at lattice site (1,1) moves towards grain 10 at (2,2) until their gap (0.03) is inside the
  // skin; it leaves 4 and 1 beyond the skin and comes closer to 6 and 9.
  s.particles.set_position(5, s.particles.position(5) + Vec<2>(0.26, 0.26));
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  auto listed = [&](std::uint32_t a, std::uint32_t b) {
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
      if (s.pairs.i[k] == a && s.pairs.j[k] == b) return true;
    return false;
  };
  EXPECT_FALSE(listed(5, 10));
  EXPECT_TRUE(listed(5, 6));
  EXPECT_TRUE(listed(5, 9));
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    bool was_frozen = false;
    for (std::size_t o = 0; o < frozen_pairs.size(); ++o) was_frozen |= frozen_pairs.key(o) == s.pairs.key(k);
    EXPECT_TRUE(was_frozen) << "pair " << s.pairs.i[k] << "-" << s.pairs.j[k] << " created while frozen";
  }
  s.neighbors.unfreeze();
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  EXPECT_TRUE(listed(5, 10));
}

TEST(VerletList, FreezeAlsoRestrictsWallContacts) {
  const contact::ContactModel model = scenarios::soft_springs();
  scenarios::SquareLatticeDef def;
  def.cells_per_side = 3;
  def.overlap = 0.01;
  def.skin = 0.05;
  def.walls = true;
  auto s = scenarios::square_lattice<2>(def, model);
  dynamics::prepare(s);
  const std::size_t wall_contacts = s.wall_contacts.size();
  EXPECT_EQ(wall_contacts, 12u);  // 3 grains on each of 4 walls
  // Grain 4 (the centre) touches no wall; pull it towards the lower x wall after freezing.
  s.neighbors.freeze(s.pairs, s.wall_contacts);
  s.particles.set_position(4, Vec<2>(0.52, s.particles.position(4)[1]));
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  EXPECT_EQ(s.wall_contacts.size(), wall_contacts);
  s.neighbors.unfreeze();
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  EXPECT_EQ(s.wall_contacts.size(), wall_contacts + 1);
}

TEST(VerletList, NeedsRebuildOnceAGrainMovedMoreThanHalfTheSkin) {
  for (int axis = 0; axis < 3; ++axis) {
    auto s = gas<3>(21, 100, 0.2);
    const double skin = s.neighbors.skin;
    EXPECT_TRUE(s.neighbors.needs_rebuild(s.particles, s.cell)) << "never built";
    s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
    EXPECT_FALSE(s.neighbors.needs_rebuild(s.particles, s.cell));
    const Vec<3> x0 = s.particles.position(17);
    s.particles.set_position(17, x0 + 0.49 * skin * Vec<3>::Unit(axis));
    EXPECT_FALSE(s.neighbors.needs_rebuild(s.particles, s.cell)) << "0.49 skin along " << axis;
    s.particles.set_position(17, x0 + 0.51 * skin * Vec<3>::Unit(axis));
    EXPECT_TRUE(s.neighbors.needs_rebuild(s.particles, s.cell)) << "0.51 skin along " << axis;
    s.particles.set_position(17, x0);
    EXPECT_FALSE(s.neighbors.needs_rebuild(s.particles, s.cell));
  }
}

TEST(VerletList, NeedsRebuildWhenThePeriodicCellDeforms) {
  auto s = gas<3>(22, 100, 0.2);
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  // An affine deformation moves no grain relative to the flow but changes gaps by strain x length.
  const Mat<3> h0 = s.cell.h;
  s.cell.h(0, 0) *= 1.0 - 1e-4;
  EXPECT_FALSE(s.neighbors.needs_rebuild(s.particles, s.cell));
  s.cell.h(0, 0) = h0(0, 0) * (1.0 - 0.2);
  EXPECT_TRUE(s.neighbors.needs_rebuild(s.particles, s.cell));
}

TEST(VerletList, RebuildWrapsGrainsIntoThePeriodicCell) {
  auto s = gas<2>(23, 50);
  const double l = s.cell.h(0, 0);
  s.particles.set_position(3, Vec<2>(-0.25 * l, 1.6 * l));
  s.neighbors.rebuild(s.particles, s.cell, s.pairs, s.wall_contacts);
  EXPECT_NEAR(s.particles.position(3)[0], 0.75 * l, 1e-12);
  EXPECT_NEAR(s.particles.position(3)[1], 0.6 * l, 1e-12);
}
