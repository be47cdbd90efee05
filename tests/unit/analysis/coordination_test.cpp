// analysis::coordination on hand-built contact networks (theory 8.3): force-carrying contacts above a
// tolerance, rattlers discarded again and again until none is left (fewer than 2 force-carrying
// contacts with friction, fewer than d + 1 without), a grain-wall contact counted once (for its
// grain), z* the coordination of the remaining grains and z = (1 - x0) z*.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <tuple>
#include <vector>

#include "staircase/analysis/coordination.hpp"
#include "test_seed.hpp"

using namespace staircase;

namespace {

struct Link {
  std::uint32_t i, j;
  double normal_force;
  bool sliding = false;
};
struct WallLink {
  std::uint32_t grain;
  std::uint8_t wall;
  double normal_force;
};

// Only the contact lists and their normal forces matter to coordination(): positions are dummies.
template <int D>
state::System<D> network(std::size_t grains, const std::vector<Link>& links, const std::vector<WallLink>& walls,
                            double friction) {
  state::System<D> s;
  for (std::size_t g = 0; g < grains; ++g) s.particles.add(Vec<D>::Constant(static_cast<double>(g)), 0.5, 1.0);
  s.contact.friction_coefficient = friction;
  for (const Link& l : links) {
    s.pairs.i.push_back(l.i);
    s.pairs.j.push_back(l.j);
    for (int a = 0; a < D; ++a) s.pairs.image[a].push_back(0);
  }
  s.pairs.history.resize(links.size());
  for (std::size_t c = 0; c < links.size(); ++c) {
    s.pairs.history.normal_force[c] = links[c].normal_force;
    s.pairs.history.sliding[c] = links[c].sliding ? 1 : 0;
  }
  for (const WallLink& w : walls) {
    s.wall_contacts.particle.push_back(w.grain);
    s.wall_contacts.wall.push_back(w.wall);
  }
  s.wall_contacts.history.resize(walls.size());
  for (std::size_t c = 0; c < walls.size(); ++c) s.wall_contacts.history.normal_force[c] = walls[c].normal_force;
  return s;
}

}  // namespace

TEST(Coordination, RattlerRemovalIteratesUntilNoneIsLeft) {
  // Frictional disks: a triangle 0-1-2 (2 contacts each), a chain 2-3-4 hanging from it, and 5 alone.
  // Pass 1 removes 4 (one contact) and 5 (none); pass 2 removes 3, left with one; the triangle stays.
  const auto s = network<2>(6, {{0, 1, 1.0}, {1, 2, 2.0}, {0, 2, 1.5}, {2, 3, 0.5}, {3, 4, 0.5}}, {}, 0.3);
  const analysis::Coordination c = analysis::coordination(s);
  const std::vector<bool> expected = {false, false, false, true, true, true};
  EXPECT_EQ(c.rattler, expected);
  EXPECT_DOUBLE_EQ(c.rattler_fraction, 0.5);
  EXPECT_DOUBLE_EQ(c.z_star, 2.0);  // 3 contacts among 3 grains
  EXPECT_EQ(c.grain_contacts, 5u);
  // z = (1 - x0) z*: the contacts of rattlers, which cannot be in equilibrium, carry no force.
  EXPECT_DOUBLE_EQ(c.z, (1.0 - c.rattler_fraction) * c.z_star);
  EXPECT_DOUBLE_EQ(c.z, 1.0);
}

TEST(Coordination, FrictionlessGrainsNeedDPlusOneContacts) {
  // 2D: the complete graph on 0-3 (3 contacts each) and grain 4 touching 0 and 1 only: a rattler.
  {
    const auto s = network<2>(5, {{0, 1, 1}, {0, 2, 1}, {0, 3, 1}, {1, 2, 1}, {1, 3, 1}, {2, 3, 1}, {0, 4, 1}, {1, 4, 1}},
                              {}, 0.0);
    const analysis::Coordination c = analysis::coordination(s);
    EXPECT_TRUE(c.rattler[4]);
    EXPECT_DOUBLE_EQ(c.rattler_fraction, 0.2);
    EXPECT_DOUBLE_EQ(c.z_star, 3.0);
    EXPECT_DOUBLE_EQ(c.z, 0.8 * 3.0);
    // With friction two contacts suffice.
    auto frictional = s;
    frictional.contact.friction_coefficient = 0.1;
    EXPECT_FALSE(analysis::coordination(frictional).rattler[4]);
  }
  // 3D: the complete graph on 0-4 (4 contacts each) and grain 5 with 3 contacts: a rattler.
  {
    std::vector<Link> links;
    for (std::uint32_t a = 0; a < 5; ++a)
      for (std::uint32_t b = a + 1; b < 5; ++b) links.push_back({a, b, 1.0});
    for (std::uint32_t a = 0; a < 3; ++a) links.push_back({a, 5, 1.0});
    const analysis::Coordination c = analysis::coordination(network<3>(6, links, {}, 0.0));
    EXPECT_TRUE(c.rattler[5]);
    for (int g = 0; g < 5; ++g) EXPECT_FALSE(c.rattler[g]);
    EXPECT_DOUBLE_EQ(c.z_star, 4.0);
  }
}

TEST(Coordination, WallContactsCountOnceForTheirGrain) {
  // Grain 0 touches the walls x = 0 (index 0) and y = 0 (index 2) and grain 1; grain 1 touches
  // grain 0 and the wall x = L (index 1): z = (2 * 1 + 3) / 2 = 2.5.
  const auto s = network<2>(2, {{0, 1, 1.0}}, {{0, 0, 1.0}, {0, 2, 1.0}, {1, 1, 1.0}}, 0.3);
  const analysis::Coordination c = analysis::coordination(s);
  EXPECT_EQ(c.wall_contacts, 3u);
  EXPECT_EQ(c.grain_contacts, 1u);
  EXPECT_DOUBLE_EQ(c.z, 2.5);
  EXPECT_DOUBLE_EQ(c.z_star, 2.5);
  EXPECT_DOUBLE_EQ(c.rattler_fraction, 0.0);
  // A wall contact alone does not hold a frictional grain: grain 2 with one wall contact is a rattler.
  const auto t = network<2>(3, {{0, 1, 1.0}}, {{0, 0, 1.0}, {0, 2, 1.0}, {1, 1, 1.0}, {2, 3, 1.0}}, 0.3);
  const analysis::Coordination d = analysis::coordination(t);
  EXPECT_TRUE(d.rattler[2]);
  EXPECT_DOUBLE_EQ(d.z_star, 2.5);
  EXPECT_DOUBLE_EQ(d.z, (1.0 - d.rattler_fraction) * d.z_star);
}

TEST(Coordination, ContactsBelowForceToleranceDoNotCarryForce) {
  // The threshold is the tolerance times the mean normal force of the touching contacts.
  const auto s = network<2>(4, {{0, 1, 1.0}, {1, 2, 1.0}, {0, 2, 1.0}, {0, 3, 1e-12}, {1, 3, 1e-12}}, {}, 0.3);
  const analysis::Coordination c = analysis::coordination(s);
  EXPECT_EQ(c.grain_contacts, 3u);
  EXPECT_TRUE(c.rattler[3]);
  EXPECT_DOUBLE_EQ(c.z_star, 2.0);
  // With a looser tolerance than 1e-12 / mean, they count.
  const analysis::Coordination loose = analysis::coordination(s, 1e-15);
  EXPECT_EQ(loose.grain_contacts, 5u);
  EXPECT_FALSE(loose.rattler[3]);
}

TEST(Coordination, SlidingFractionCountsForceCarryingContacts) {
  const auto s = network<2>(3, {{0, 1, 1.0, true}, {1, 2, 1.0}, {0, 2, 1.0}, {0, 2, 0.0, true}}, {}, 0.3);
  const analysis::Coordination c = analysis::coordination(s);
  EXPECT_EQ(c.sliding_contacts, 1u);
  EXPECT_DOUBLE_EQ(c.sliding_fraction, 1.0 / 3.0);
}

TEST(Coordination, BackboneIdentityHoldsOnRandomNetworks) {
  // z = (1 - x0) z* exactly, and no remaining grain is below the threshold, on random graphs with
  // many low-degree grains (so that removal cascades).
  std::mt19937_64 rng(scenarios::test_seed(31));
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 60;
    std::vector<Link> links;
    std::vector<WallLink> walls;
    std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
    std::uniform_real_distribution<double> force(0.1, 2.0);
    for (int k = 0; k < 80; ++k) {
      std::uint32_t a = pick(rng), b = pick(rng);
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      links.push_back({a, b, force(rng)});
    }
    for (int k = 0; k < 8; ++k) walls.push_back({pick(rng), static_cast<std::uint8_t>(k % 4), force(rng)});
    const double friction = trial % 2 ? 0.0 : 0.3;
    const auto s = network<2>(n, links, walls, friction);
    const analysis::Coordination c = analysis::coordination(s);
    EXPECT_NEAR(c.z, (1.0 - c.rattler_fraction) * c.z_star, 1e-14) << "trial " << trial;
    // Every kept grain has enough force-carrying contacts among kept grains and walls.
    std::vector<int> count(n, 0);
    for (const Link& l : links)
      if (!c.rattler[l.i] && !c.rattler[l.j]) ++count[l.i], ++count[l.j];
    for (const WallLink& w : walls) ++count[w.grain];
    for (std::size_t g = 0; g < n; ++g) {
      if (!c.rattler[g]) {
        EXPECT_GE(count[g], friction > 0.0 ? 2 : 3) << "trial " << trial << ", grain " << g;
      }
    }
  }
}
