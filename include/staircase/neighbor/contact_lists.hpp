#pragma once
// Candidate contacts and their history, as structure of arrays. A grain pair (i < j) is kept from
// one neighbour-list build to the next with its tangential spring. The pair list has two groups:
// pairs touching when the list was built come first ([0, active), sorted by (i, j)), then the idle
// ones, sorted by their gap at the build (ties by (i, j)). The order depends only on the state at
// the build, so every sum over the list is deterministic. The force loop resolves the first group in
// full; of the idle group it only probes the pairs whose gap at the build is within the distance
// the grains can have closed since (VerletList::gap_closure), a prefix of the group: in a dense
// packing about 40 % of the candidates within the skin do not touch, and in a slow quasistatic test
// most of them are never even probed. In a periodic cell a pair is stored with the image of j that
// is nearest to i: the branch vector is l = x_j - x_i + H image.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "staircase/geometry/vector_types.hpp"

namespace staircase::neighbor {

// State carried by a contact between steps, plus what the last step found (for measurements).
template <int D>
struct ContactHistory {
  std::array<std::vector<double>, D> tangential_force;  // F_T on j (on the wall) [force]
  std::vector<double> normal_force;                     // F_N of the last step, 0 if not touching
  std::vector<double> tangential_stiffness;             // K_T of the last step (Mindlin rescaling)
  // h_p: F_N = F_el(h - h_p); 0 but under associated sliding, which makes it negative (dilation).
  std::vector<double> plastic_overlap;
  // On the Coulomb cone at the last step. 32-bit like the pair indices: a byte column in the force
  // loop made GCC vectorize it 64 pairs at a time (the factor of the narrowest type), which spilled
  // most of its registers: the one-thread step took 0.066 instead of 0.051 us per particle-step.
  std::vector<std::uint32_t> sliding;

  std::size_t size() const { return normal_force.size(); }
  void resize(std::size_t n) {
    for (auto& a : tangential_force) a.assign(n, 0.0);
    normal_force.assign(n, 0.0);
    tangential_stiffness.assign(n, 0.0);
    plastic_overlap.assign(n, 0.0);
    sliding.assign(n, 0);
  }
  void copy_entry(std::size_t to, const ContactHistory& from, std::size_t k) {
    for (int d = 0; d < D; ++d) tangential_force[d][to] = from.tangential_force[d][k];
    normal_force[to] = from.normal_force[k];
    tangential_stiffness[to] = from.tangential_stiffness[k];
    plastic_overlap[to] = from.plastic_overlap[k];
    sliding[to] = from.sliding[k];
  }
  // Reorders the entries: entry k of the result is entry order[k] of this one.
  void permute(const std::vector<std::uint32_t>& order) {
    auto apply = [&](auto& v) {
      auto copy = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    for (auto& a : tangential_force) apply(a);
    apply(normal_force);
    apply(tangential_stiffness);
    apply(plastic_overlap);
    apply(sliding);
  }
  void clear_entry(std::size_t k) {
    for (int d = 0; d < D; ++d) tangential_force[d][k] = 0.0;
    normal_force[k] = 0.0;
    tangential_stiffness[k] = 0.0;
    plastic_overlap[k] = 0.0;
    sliding[k] = 0;
  }
  Vec<D> tangential(std::size_t k) const {
    Vec<D> t;
    for (int d = 0; d < D; ++d) t[d] = tangential_force[d][k];
    return t;
  }
  void set_tangential(std::size_t k, const Vec<D>& t) {
    for (int d = 0; d < D; ++d) tangential_force[d][k] = t[d];
  }
};

template <int D>
struct PairList {
  std::vector<std::uint32_t> i;
  std::vector<std::uint32_t> j;
  std::array<std::vector<std::int32_t>, D> image;  // periodic image of j, in cell vectors (32-bit: see sliding)
  // Pair constants cached at each list build, so that the force loop reads one stream per pair
  // instead of the two grains' radii and masses: R_i + R_j, R_i R_j / (R_i + R_j), m_i m_j / (m_i + m_j).
  // Changing radii or masses requires a rebuild (dynamics::prepare).
  std::vector<double> contact_distance;
  std::vector<double> effective_radius;
  std::vector<double> effective_mass;
  std::vector<double> gap_at_build;  // |l| - (R_i + R_j) at the last build (0 in the active group)
  ContactHistory<D> history;
  std::size_t active = 0;  // pairs [0, active) were touching at the last build

  std::size_t size() const { return i.size(); }
  // Reorders every array: pair k of the result is pair order[k] of this list.
  void permute(const std::vector<std::uint32_t>& order) {
    auto apply = [&](auto& v) {
      auto copy = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = copy[order[k]];
    };
    apply(i);
    apply(j);
    for (auto& a : image) apply(a);
    apply(contact_distance);
    apply(effective_radius);
    apply(effective_mass);
    if (gap_at_build.size() == order.size()) apply(gap_at_build);
    history.permute(order);
  }
  // Pair indices in (i, j) order, whatever the grouping.
  std::vector<std::uint32_t> key_order() const {
    std::vector<std::uint32_t> order(size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(k);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
    return order;
  }
  // End of the idle pairs that may touch once gaps have closed by up to closure: [active, end).
  std::size_t probe_end(double closure) const {
    if (gap_at_build.size() != size()) return size();  // built by hand: probe every idle pair
    const auto first = gap_at_build.begin() + static_cast<std::ptrdiff_t>(std::min(active, size()));
    return static_cast<std::size_t>(std::upper_bound(first, gap_at_build.end(), closure) - gap_at_build.begin());
  }
  static std::uint64_t key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; }
  std::uint64_t key(std::size_t k) const { return key(i[k], j[k]); }
  Vec<D> image_vector(std::size_t k) const {
    Vec<D> n;
    for (int d = 0; d < D; ++d) n[d] = image[d][k];
    return n;
  }
};

// Wall index: 2 k for the fixed wall at x_k = 0, 2 k + 1 for the mobile wall at x_k = H_kk.
template <int D>
struct WallContactList {
  std::vector<std::uint32_t> particle;
  std::vector<std::uint8_t> wall;
  ContactHistory<D> history;

  std::size_t size() const { return particle.size(); }
  static std::uint64_t key(std::uint32_t p, std::uint8_t w) { return (std::uint64_t(p) << 8) | w; }
  std::uint64_t key(std::size_t k) const { return key(particle[k], wall[k]); }
};

}  // namespace staircase::neighbor
