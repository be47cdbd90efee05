#include "staircase/neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "staircase/core/assert.hpp"

namespace staircase::neighbor {

template <int D>
Mat<D> periodic_affine_map(const geometry::Cell<D>& cell, const Mat<D>& h_from, const Mat<D>& h_to) {
  Mat<D> f = h_to * h_from.inverse();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b)
      if (!cell.periodic(a) || !cell.periodic(b)) f(a, b) = (a == b) ? 1.0 : 0.0;
  return f;
}

template <int D>
typename VerletList<D>::Motion VerletList<D>::motion(const geometry::Particles<D>& particles,
                                                     const geometry::Cell<D>& cell) const {
  Motion m;
  if (builds_ == 0 || x_at_build_[0].size() != particles.size()) {
    m.closure = std::numeric_limits<double>::infinity();
    m.rebuild = true;
    return m;
  }
  const Mat<D> f = periodic_affine_map(cell, h_at_build_, cell.h);
  const double max_move = largest_move(particles, f);
  m.max_move = max_move;
  m.measured = true;
  // A gap changes by at most the two grains' own moves plus the affine change of the branch vector.
  m.closure = 2.0 * max_move + (f - Mat<D>::Identity()).norm() * (2.0 * largest_radius_ + skin);
  double wall_move = 0.0;
  for (int k = 0; k < D; ++k)
    if (cell.walled(k)) wall_move = std::max(wall_move, std::abs(cell.h(k, k) - h_at_build_(k, k)));
  m.rebuild = m.closure > skin || max_move + wall_move > skin;
  return m;
}

template <int D>
double VerletList<D>::squared_move(const geometry::Particles<D>& particles, const Mat<D>& f, std::size_t k) const {
  double move2 = 0.0;
  for (int a = 0; a < D; ++a) {
    double affine = 0.0;
    for (int b = 0; b < D; ++b) affine += f(a, b) * x_at_build_[b][k];
    const double dx = particles.x[a][k] - affine;
    move2 += dx * dx;
  }
  return move2;
}

template <int D>
double VerletList<D>::largest_move(const geometry::Particles<D>& particles, const Mat<D>& f) const {
  double max_move2 = 0.0;
  bool finite = true;  // a max passes NaN over: a grain whose position is NaN is flagged apart
  const std::size_t n = particles.size();
#pragma omp parallel for schedule(static) reduction(max : max_move2) reduction(&& : finite) if (n >= 1024)
  for (std::size_t k = 0; k < n; ++k) {
    const double move2 = squared_move(particles, f, k);
    max_move2 = std::max(max_move2, move2);
    finite = finite && std::isfinite(move2);
  }
  return finite ? std::sqrt(max_move2) : std::numeric_limits<double>::infinity();
}

template <int D>
std::uint32_t VerletList<D>::farthest_grain(const geometry::Particles<D>& particles, const Mat<D>& f) const {
  std::uint32_t worst = 0;
  double worst_move2 = -1.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const double move2 = squared_move(particles, f, k);
    if (!std::isfinite(move2)) return static_cast<std::uint32_t>(k);
    if (move2 > worst_move2) {
      worst_move2 = move2;
      worst = static_cast<std::uint32_t>(k);
    }
  }
  return worst;
}

template <int D>
double VerletList<D>::gap_closure(const geometry::Particles<D>& particles, const geometry::Cell<D>& cell) {
  const Motion m = motion(particles, cell);
  if (!std::isfinite(m.closure)) return m.closure;
  closure_ = std::max(closure_, m.closure);  // never shrinks: a pair probed once stays probed until the next build
  return closure_;
}

template <int D>
double VerletList<D>::update(geometry::Particles<D>& particles, const geometry::Cell<D>& cell, PairList<D>& pairs,
                             WallContactList<D>& walls) {
  const Motion m = motion(particles, cell);
  if (m.measured) {
    // No grain crosses the whole cell between two builds (a build follows any move beyond the
    // skin): one that did, or whose position is not finite, has blown up.
    double extent = 0.0;
    for (int a = 0; a < D; ++a) extent += std::abs(h_at_build_(a, a));
    if (!(m.max_move <= extent))
      throw RunawayMotion(farthest_grain(particles, periodic_affine_map(cell, h_at_build_, cell.h)), m.max_move);
  }
  if (m.rebuild) {
    rebuild(particles, cell, pairs, walls);
    return 0.0;  // grains are where the list was built
  }
  closure_ = std::max(closure_, m.closure);
  return closure_;
}

template <int D>
bool VerletList<D>::needs_rebuild(const geometry::Particles<D>& particles, const geometry::Cell<D>& cell) const {
  return motion(particles, cell).rebuild;
}

namespace {

// Sorted-key merge: carries each surviving contact's history from the old list into the new one,
// both walked in key order (old_order lists the old entries by key).
template <int D, class NewList, class OldList>
void carry_history(NewList& fresh, const OldList& old, const std::vector<std::uint32_t>& old_order) {
  fresh.history.resize(fresh.size());
  std::size_t o = 0;
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    const std::uint64_t key = fresh.key(k);
    while (o < old_order.size() && old.key(old_order[o]) < key) ++o;
    if (o < old_order.size() && old.key(old_order[o]) == key) fresh.history.copy_entry(k, old.history, old_order[o]);
  }
}

std::vector<std::uint32_t> identity_order(std::size_t n) {
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(k);
  return order;
}

// Groups a fresh (key-sorted) list: pairs that touch now first, in key order, then the others by
// their gap (stable, so ties stay in key order). An idle pair's history is cleared (it does not
// touch, which is what its next force evaluation would find anyway), except that of a pair that has
// dilated under associated sliding (h_p < 0): it may press with its grains apart.
template <int D>
void group_touching_first(PairList<D>& pairs, const geometry::Particles<D>& particles, const Mat<D>& h) {
  pairs.gap_at_build.assign(pairs.size(), 0.0);
  std::vector<std::uint32_t> order;
  order.reserve(pairs.size());
  std::vector<std::uint32_t> idle;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Vec<D> l = particles.position(pairs.j[k]) - particles.position(pairs.i[k]) + h * pairs.image_vector(k);
    const double reach = pairs.contact_distance[k];
    if (l.squaredNorm() < reach * reach) {
      order.push_back(static_cast<std::uint32_t>(k));
    } else {
      pairs.gap_at_build[k] = l.norm() - reach;
      if (!(pairs.history.plastic_overlap[k] < 0.0)) pairs.history.clear_entry(k);
      idle.push_back(static_cast<std::uint32_t>(k));
    }
  }
  std::stable_sort(idle.begin(), idle.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return pairs.gap_at_build[a] < pairs.gap_at_build[b]; });
  pairs.active = order.size();
  order.insert(order.end(), idle.begin(), idle.end());
  pairs.permute(order);
}

bool allowed(const std::vector<std::uint64_t>& sorted_keys, std::uint64_t key) {
  return std::binary_search(sorted_keys.begin(), sorted_keys.end(), key);
}

}  // namespace

template <int D>
void VerletList<D>::rebuild(geometry::Particles<D>& particles, const geometry::Cell<D>& cell, PairList<D>& pairs,
                            WallContactList<D>& walls) {
  const std::size_t n = particles.size();
  largest_radius_ = particles.largest_radius();
  const double cutoff = 2.0 * largest_radius_ + skin;
  const Mat<D> h_inv = cell.h.inverse();

  // Wrap grains into the periodic cell: reduced coordinates in [0, 1) along periodic axes.
  for (std::size_t k = 0; k < n; ++k) {
    Vec<D> x = particles.position(k);
    Vec<D> s = h_inv * x;
    Vec<D> shift = Vec<D>::Zero();
    for (int a = 0; a < D; ++a)
      if (cell.periodic(a)) shift[a] = std::floor(s[a]);
    if (shift.squaredNorm() > 0.0) particles.set_position(k, x - cell.h * shift);
  }

  // Bins in reduced coordinates; their perpendicular width is at least the cutoff.
  // A sparse system (a dilute gas, a file with a vast box) would get far more bins than grains:
  // fewer, wider bins hold the same pairs, so their number is kept within a few per grain.
  std::array<double, D> wanted{};
  double wanted_total = 1.0;
  for (int a = 0; a < D; ++a) {
    const double width = 1.0 / h_inv.row(a).norm();  // distance between the two faces normal to s_a
    if (cell.periodic(a) && width < 2.0 * cutoff)
      throw CellTooThin("cell: periodic width along axis " + std::to_string(a) +
                                  " must exceed twice the neighbour cutoff (largest diameter + skin)");
    wanted[a] = std::max(1.0, std::floor(width / cutoff));
    wanted_total *= wanted[a];
  }
  const double most_bins = 4.0 * static_cast<double>(n) + 64.0;
  const double shrink = wanted_total > most_bins ? std::pow(most_bins / wanted_total, 1.0 / D) : 1.0;
  std::array<int, D> bins{};
  std::size_t total_bins = 1;
  for (int a = 0; a < D; ++a) {
    bins[a] = static_cast<int>(std::clamp(std::floor(wanted[a] * shrink), 1.0, most_bins));
    total_bins *= static_cast<std::size_t>(bins[a]);
  }

  std::vector<Vec<D>> reduced(n);
  std::vector<std::uint32_t> bin_of(n);
  std::vector<std::uint32_t> bin_start(total_bins + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    reduced[k] = h_inv * particles.position(k);
    std::size_t flat = 0;
    for (int a = D - 1; a >= 0; --a) {
      int b = static_cast<int>(std::floor(reduced[k][a] * bins[a]));
      b = std::clamp(b, 0, bins[a] - 1);
      flat = flat * static_cast<std::size_t>(bins[a]) + static_cast<std::size_t>(b);
    }
    bin_of[k] = static_cast<std::uint32_t>(flat);
    ++bin_start[flat + 1];
  }
  for (std::size_t b = 0; b < total_bins; ++b) bin_start[b + 1] += bin_start[b];
  std::vector<std::uint32_t> bin_members(n);
  {
    std::vector<std::uint32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) bin_members[fill[bin_of[k]]++] = static_cast<std::uint32_t>(k);
  }

  // Neighbouring bins of every bin, each listed once even when an axis has only one or two bins.
  auto neighbour_bins = [&](std::uint32_t flat) {
    std::array<int, D> index{};
    std::size_t rest = flat;
    for (int a = 0; a < D; ++a) {
      index[a] = static_cast<int>(rest % static_cast<std::size_t>(bins[a]));
      rest /= static_cast<std::size_t>(bins[a]);
    }
    std::array<std::vector<int>, D> choices;
    for (int a = 0; a < D; ++a) {
      for (int off = -1; off <= 1; ++off) {
        int b = index[a] + off;
        if (cell.periodic(a)) b = (b % bins[a] + bins[a]) % bins[a];
        else if (b < 0 || b >= bins[a]) continue;
        if (std::find(choices[a].begin(), choices[a].end(), b) == choices[a].end()) choices[a].push_back(b);
      }
    }
    std::vector<std::uint32_t> out;
    std::array<std::size_t, D> pick{};
    while (true) {
      std::size_t f = 0;
      for (int a = D - 1; a >= 0; --a)
        f = f * static_cast<std::size_t>(bins[a]) + static_cast<std::size_t>(choices[a][pick[a]]);
      out.push_back(static_cast<std::uint32_t>(f));
      int a = 0;
      while (a < D && ++pick[a] == choices[a].size()) pick[a++] = 0;
      if (a == D) break;
    }
    return out;
  };
  std::vector<std::vector<std::uint32_t>> neighbours_of_bin(total_bins);

  PairList<D> fresh;
  std::vector<std::pair<std::uint32_t, Vec<D>>> found;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t bi = bin_of[i];
    if (neighbours_of_bin[bi].empty()) neighbours_of_bin[bi] = neighbour_bins(bi);
    found.clear();
    for (std::uint32_t nb : neighbours_of_bin[bi]) {
      for (std::uint32_t m = bin_start[nb]; m < bin_start[nb + 1]; ++m) {
        const std::uint32_t j = bin_members[m];
        if (j <= i) continue;
        Vec<D> ds = reduced[j] - reduced[i];
        Vec<D> image = Vec<D>::Zero();
        for (int a = 0; a < D; ++a)
          if (cell.periodic(a)) image[a] = -std::round(ds[a]);
        const Vec<D> l = cell.h * (ds + image);
        const double reach = particles.radius[i] + particles.radius[j] + skin;
        if (l.squaredNorm() >= reach * reach) continue;
        if (frozen_ && !allowed(allowed_pairs_, PairList<D>::key(static_cast<std::uint32_t>(i), j))) continue;
        found.emplace_back(j, image);
      }
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [j, image] : found) {
      // The pair key, the merge of the histories and every sum in pair order rely on i < j.
      STAIRCASE_ASSERT(static_cast<std::uint32_t>(i) < j, "a pair of the neighbour list is stored as (i, j) with i < j");
      fresh.i.push_back(static_cast<std::uint32_t>(i));
      fresh.j.push_back(j);
      for (int a = 0; a < D; ++a) fresh.image[a].push_back(static_cast<std::int32_t>(image[a]));
      const double ri = particles.radius[i], rj = particles.radius[j];
      const double mi = particles.mass[i], mj = particles.mass[j];
      fresh.contact_distance.push_back(ri + rj);
      fresh.effective_radius.push_back(ri * rj / (ri + rj));
      fresh.effective_mass.push_back(mi * mj / (mi + mj));
    }
  }
  carry_history<D>(fresh, pairs, pairs.key_order());
  group_touching_first<D>(fresh, particles, cell.h);
  pairs = std::move(fresh);

  WallContactList<D> fresh_walls;
  for (std::size_t k = 0; k < n; ++k) {
    for (int a = 0; a < D; ++a) {
      if (!cell.walled(a)) continue;
      const double r = particles.radius[k] + skin;
      const double xa = particles.x[a][k];
      for (int side = 0; side < 2; ++side) {
        const double gap = side == 0 ? xa : cell.h(a, a) - xa;
        if (gap >= r) continue;
        const auto wall = static_cast<std::uint8_t>(2 * a + side);
        if (frozen_ && !allowed(allowed_walls_, WallContactList<D>::key(static_cast<std::uint32_t>(k), wall))) continue;
        fresh_walls.particle.push_back(static_cast<std::uint32_t>(k));
        fresh_walls.wall.push_back(wall);
      }
    }
  }
  carry_history<D>(fresh_walls, walls, identity_order(walls.size()));
  walls = std::move(fresh_walls);

  // Incidence of the active group only: the few idle pairs that come to touch are added after the
  // gather, in pair order, which keeps each grain's sum in pair order.
  incidence_.offsets.assign(n + 1, 0);
  std::vector<std::uint32_t> as_j(n, 0);
  for (std::size_t p = 0; p < pairs.active; ++p) {
    ++incidence_.offsets[pairs.i[p] + 1];
    ++incidence_.offsets[pairs.j[p] + 1];
    ++as_j[pairs.j[p]];
  }
  for (std::size_t k = 0; k < n; ++k) incidence_.offsets[k + 1] += incidence_.offsets[k];
  incidence_.first_as_i.resize(n);
  for (std::size_t k = 0; k < n; ++k) incidence_.first_as_i[k] = incidence_.offsets[k] + as_j[k];
  incidence_.entries.assign(2 * pairs.active, 0);
  {
    std::vector<std::uint32_t> fill_j(incidence_.offsets.begin(), incidence_.offsets.end() - 1);
    std::vector<std::uint32_t> fill_i = incidence_.first_as_i;
    for (std::size_t p = 0; p < pairs.active; ++p) {
      incidence_.entries[fill_i[pairs.i[p]]++] = static_cast<std::uint32_t>(p);
      incidence_.entries[fill_j[pairs.j[p]]++] = static_cast<std::uint32_t>(p);
    }
  }

  for (int a = 0; a < D; ++a) x_at_build_[a] = particles.x[a];
  h_at_build_ = cell.h;
  closure_ = 0.0;
  ++builds_;
}

template <int D>
void VerletList<D>::freeze(const PairList<D>& pairs, const WallContactList<D>& walls) {
  allowed_pairs_.clear();
  allowed_walls_.clear();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.history.normal_force[k] > 0.0) allowed_pairs_.push_back(pairs.key(k));
  for (std::size_t k = 0; k < walls.size(); ++k)
    if (walls.history.normal_force[k] > 0.0) allowed_walls_.push_back(walls.key(k));
  std::sort(allowed_pairs_.begin(), allowed_pairs_.end());
  std::sort(allowed_walls_.begin(), allowed_walls_.end());
  frozen_ = true;
}

template <int D>
void VerletList<D>::freeze_on(std::vector<std::uint64_t> pair_keys, std::vector<std::uint64_t> wall_keys) {
  allowed_pairs_ = std::move(pair_keys);
  allowed_walls_ = std::move(wall_keys);
  std::sort(allowed_pairs_.begin(), allowed_pairs_.end());
  std::sort(allowed_walls_.begin(), allowed_walls_.end());
  frozen_ = true;
}

template class VerletList<2>;
template class VerletList<3>;
template Mat<2> periodic_affine_map(const geometry::Cell<2>&, const Mat<2>&, const Mat<2>&);
template Mat<3> periodic_affine_map(const geometry::Cell<3>&, const Mat<3>&, const Mat<3>&);

}  // namespace staircase::neighbor
