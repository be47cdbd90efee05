#pragma once
// Candidate contacts from a cell list with a Verlet skin. A pair is a candidate when its gap is below
// the skin; the list stays valid until the grains have moved (relative to the affine motion of a
// periodic cell) or the cell has deformed enough to close a gap of one skin, which
// needs_rebuild() bounds conservatively. Rebuilding wraps grains back into a periodic cell, keeps
// contact history by pair, and lists pairs in (i, j) order. Optionally (no contact creation, NCC)
// rebuilds keep only the pairs and wall contacts present when freeze() was called.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "staircase/geometry/cell.hpp"
#include "staircase/geometry/particles.hpp"
#include "staircase/neighbor/contact_lists.hpp"

namespace staircase::neighbor {

// For each grain, the indices of the active pairs (touching at the build) it takes part in: lets a
// parallel pass gather per-pair forces onto grains in a fixed order, so results do not depend on the
// thread count. Idle pairs that come to touch are added afterwards in pair order. A grain's pairs as
// j come first, then its pairs as i, each run ascending; since the active group is sorted by (i, j)
// that is pair order, and the gather needs no branch on the side (a branch that mispredicted about
// once per grain).
struct Incidence {
  std::vector<std::uint32_t> offsets;     // size N + 1
  std::vector<std::uint32_t> first_as_i;  // size N: entries [offsets[g], first_as_i[g]) have g as j
  std::vector<std::uint32_t> entries;     // pair index
};

// A grain that moved farther than the whole cell since the last build, or to a position that is
// not finite: no list can follow it (a rebuild would bin infinities). update() throws it instead
// of rebuilding; the integrator turns it into the report of a blown-up state.
class RunawayMotion : public std::runtime_error {
 public:
  RunawayMotion(std::uint32_t grain_index, double distance)
      : std::runtime_error("a grain ran away from the neighbour list"), grain(grain_index), moved(distance) {}
  std::uint32_t grain;
  double moved;  // [length] since the last build (NaN or inf for a non-finite position)
};

// A periodic cell too thin for the minimum-image convention (width under twice the cutoff): a
// sample given so, or one whose cell collapsed under its applied stresses. An input error for the
// first (it derives from invalid_argument); a relaxation that meets it has found no equilibrium.
class CellTooThin : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

template <int D>
class VerletList {
 public:
  double skin = 0.0;  // [length]

  bool needs_rebuild(const geometry::Particles<D>& particles, const geometry::Cell<D>& cell) const;
  // Largest amount by which any gap can have closed since the last build (both grains' moves
  // relative to the affine map, plus the affine change of a branch vector), the running maximum
  // since that build; infinite before the first build.
  double gap_closure(const geometry::Particles<D>& particles, const geometry::Cell<D>& cell);
  // The integrator's per-step call: rebuilds if needs_rebuild() would say so, and returns
  // gap_closure() (0 right after a rebuild), with one pass over the grains for both.
  double update(geometry::Particles<D>& particles, const geometry::Cell<D>& cell, PairList<D>& pairs,
                WallContactList<D>& walls);
  void rebuild(geometry::Particles<D>& particles, const geometry::Cell<D>& cell, PairList<D>& pairs,
               WallContactList<D>& walls);

  // No contact creation: from now on only contacts touching now (F_N > 0) can be candidates.
  void freeze(const PairList<D>& pairs, const WallContactList<D>& walls);
  void unfreeze() { frozen_ = false; }
  bool frozen() const { return frozen_; }
  // The contacts allowed while frozen (PairList / WallContactList keys, sorted), and freezing on a
  // saved set of them: a checkpoint keeps the set of the start of the test, contacts that have
  // opened since included (a sample file keeps only those touching).
  const std::vector<std::uint64_t>& frozen_pairs() const { return allowed_pairs_; }
  const std::vector<std::uint64_t>& frozen_walls() const { return allowed_walls_; }
  void freeze_on(std::vector<std::uint64_t> pair_keys, std::vector<std::uint64_t> wall_keys);

  const Incidence& incidence() const { return incidence_; }
  std::int64_t builds() const { return builds_; }
  bool built() const { return builds_ > 0; }

 private:
  // How far the grains moved since the last build: the gap closure bound and the rebuild verdict.
  struct Motion {
    double closure = 0.0;
    double max_move = 0.0;  // largest grain move relative to the affine map, since the build
    bool measured = false;  // false before the first build (nothing to compare with)
    bool rebuild = false;
  };
  Motion motion(const geometry::Particles<D>& particles, const geometry::Cell<D>& cell) const;
  // Squared move of grain k since the build, relative to the affine map.
  double squared_move(const geometry::Particles<D>& particles, const Mat<D>& affine_map, std::size_t k) const;
  double largest_move(const geometry::Particles<D>& particles, const Mat<D>& affine_map) const;
  std::uint32_t farthest_grain(const geometry::Particles<D>& particles, const Mat<D>& affine_map) const;

  std::array<std::vector<double>, D> x_at_build_;
  Mat<D> h_at_build_ = Mat<D>::Identity();
  double largest_radius_ = 0.0;
  std::int64_t builds_ = 0;
  double closure_ = 0.0;
  bool frozen_ = false;
  std::vector<std::uint64_t> allowed_pairs_;
  std::vector<std::uint64_t> allowed_walls_;
  Incidence incidence_;
};

// Affine map of a periodic cell deformation from h_from to h_to, identity along walled axes.
template <int D>
Mat<D> periodic_affine_map(const geometry::Cell<D>& cell, const Mat<D>& h_from, const Mat<D>& h_to);

}  // namespace staircase::neighbor
