#include "staircase/dynamics/forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "staircase/dynamics/balanced_ranges.hpp"
#include "staircase/contact/interaction.hpp"
#include "staircase/core/multiversion.hpp"

namespace staircase::dynamics {
namespace {

// Per-pair results of the resolve pass, read by the scatter (one thread) or gather (several) pass.
template <int D>
struct PairScratch {
  std::array<std::vector<double>, D> force;                  // on j
  std::array<std::vector<double>, kRotationDofs<D>> moment;  // n x F_T
  std::vector<double> half_overlap;                          // levers are R - h/2 (centre to contact point)
  std::vector<double> damping, friction;                     // energy dissipated by each pair in the step
  std::vector<std::array<double, 2>> block_dissipation;      // damping, friction per block of pairs
  BalancedRanges resolve_ranges;                              // blocks of pairs per thread
  BalancedRanges gather_ranges;                               // grains per thread
  void resize(std::size_t n) {
    for (auto& a : force) a.resize(n);
    for (auto& a : moment) a.resize(n);
    half_overlap.resize(n);
    damping.resize(n);
    friction.resize(n);
  }
};

template <int D>
struct KernelContext {
  const geometry::Particles<D>& p;
  const Mat<D>& h;
  Mat<D> velocity_gradient;  // affine flow of a periodic cell
  bool affine;
  double dt;
  double friction;
  double damping;
  bool clip;
  bool dilatant = false;  // associated sliding (ContactModel::associated_sliding)
};

template <class T, std::size_t N>
[[gnu::always_inline]] inline std::array<T*, N> columns(std::array<std::vector<T>, N>& arrays) {
  std::array<T*, N> out;
  for (std::size_t a = 0; a < N; ++a) out[a] = arrays[a].data();
  return out;
}
template <class T, std::size_t N>
[[gnu::always_inline]] inline std::array<const T*, N> columns(const std::array<std::vector<T>, N>& arrays) {
  std::array<const T*, N> out;
  for (std::size_t a = 0; a < N; ++a) out[a] = arrays[a].data();
  return out;
}

// Raw column pointers of everything the resolve pass reads or writes, passed by value so that the
// compiler sees they cannot alias one another's storage (Eigen or std::vector members would hide
// that and stop the vectorizer).
template <int D>
struct PairArrays {
  static constexpr int R = kRotationDofs<D>;
  std::array<const double*, D> x, v;
  std::array<const double*, R> w;
  std::array<double*, D> ft, force;
  std::array<double*, R> moment;
  std::array<const std::int32_t*, D> image;
  const double* radius;
  const std::uint32_t* i;
  const std::uint32_t* j;
  const double* contact_distance;
  const double* effective_radius;
  const double* effective_mass;
  double* normal_force;
  double* stiffness;
  double* plastic_overlap;
  std::uint32_t* sliding;
  double* half_overlap;
  double* damping;
  double* friction;
};

template <int D>
PairArrays<D> pair_arrays(const geometry::Particles<D>& p, neighbor::PairList<D>& pairs, PairScratch<D>& out) {
  const auto& images = pairs.image;
  PairArrays<D> a;
  a.x = columns(p.x);
  a.v = columns(p.v);
  a.w = columns(p.w);
  a.ft = columns(pairs.history.tangential_force);
  a.force = columns(out.force);
  a.moment = columns(out.moment);
  a.image = columns(images);
  a.radius = p.radius.data();
  a.i = pairs.i.data();
  a.j = pairs.j.data();
  a.contact_distance = pairs.contact_distance.data();
  a.effective_radius = pairs.effective_radius.data();
  a.effective_mass = pairs.effective_mass.data();
  a.normal_force = pairs.history.normal_force.data();
  a.stiffness = pairs.history.tangential_stiffness.data();
  a.plastic_overlap = pairs.history.plastic_overlap.data();
  a.sliding = pairs.history.sliding.data();
  a.half_overlap = out.half_overlap.data();
  a.damping = out.damping.data();
  a.friction = out.friction.data();
  return a;
}

// The sum of x[begin, end) in 8 interleaved partial sums added in a fixed order: the same bits at
// every instruction-set level and vector width (a SIMD reduction adds in the order of its lanes),
// vectorized all the same.
[[gnu::always_inline]] inline double lane_sum(const double* x, std::size_t begin, std::size_t end) {
  constexpr std::size_t kLanes = 8;
  std::array<double, kLanes> partial{};
  std::size_t c = begin;
  for (; c + kLanes <= end; c += kLanes)
    for (std::size_t k = 0; k < kLanes; ++k) partial[k] += x[c + k];
  for (std::size_t k = 0; c < end; ++c, ++k) partial[k] += x[c];
  double sum = 0.0;
  for (double p : partial) sum += p;
  return sum;
}

// The resolve pass: every candidate pair in [begin, end) in one branch-free loop over structure-of-
// arrays data, which the compiler vectorizes (gathers for the grains' data). A pair that does not
// touch gets zero force and a cleared history.
//
// The contact point is taken midway through the overlap, at R_i - h/2 from i and R_j - h/2 from j,
// both for the relative velocity and for the torques: the two grains then share one contact point,
// so a rigid rotation of the pair gives no tangential relative velocity (objectivity, theory 4.1) and
// the pair's torques conserve angular momentum. With levers R_i and R_j (contact points h apart) a
// rigid spin w would load the spring by K_T h |w| per unit time, which is of the order of F_T itself.
// Returns the energy dissipated by damping and by friction during the step, summed over the pairs.
//
// Dilatant (associated sliding): a pair touches where its elastic overlap h - h_p is positive, and
// one that touched at the last step or has dilated (h_p < 0) and no longer does stays at the apex
// of its cone: h_p follows h, so that it presses again as soon as the grains approach.
template <int D, class Law, bool Periodic, bool Affine, bool Dilatant>
STAIRCASE_MULTIVERSION std::array<double, 2> resolve_pairs(const Law law, const PairArrays<D> arr, const SmallMat<D> h,
                                                           const SmallMat<D> grad, const contact::ContactParameters common,
                                                           const double dt, std::size_t begin, std::size_t end) {
  constexpr int R = kRotationDofs<D>;
  const auto x = arr.x, v = arr.v;
  const auto w = arr.w;
  const auto ft_store = arr.ft, force = arr.force;
  const auto moment_out = arr.moment;
  const auto image = arr.image;
  const double* radius = arr.radius;
  const std::uint32_t* pi = arr.i;
  const std::uint32_t* pj = arr.j;
  const double* contact_distance = arr.contact_distance;
  const double* effective_radius = arr.effective_radius;
  const double* effective_mass = arr.effective_mass;
  double* normal_force = arr.normal_force;
  double* stiffness = arr.stiffness;
  double* plastic = arr.plastic_overlap;
  std::uint32_t* sliding = arr.sliding;
  double* half_overlap_out = arr.half_overlap;
  double* damping_out = arr.damping;
  double* friction_out = arr.friction;
  const double mu = common.friction_coefficient, zeta = common.damping_ratio;
  const bool clip = common.clip_attraction;

#pragma omp simd
  for (std::size_t c = begin; c < end; ++c) {
    const std::uint32_t i = pi[c], j = pj[c];
    KVec<D> l, vi, vj, ft;
    KRot<D> wi, wj;
    for (int a = 0; a < D; ++a) {
      l[a] = x[a][j] - x[a][i];
      vi[a] = v[a][i];
      vj[a] = v[a][j];
      ft[a] = ft_store[a][c];
    }
    for (int a = 0; a < R; ++a) {
      wi[a] = w[a][i];
      wj[a] = w[a][j];
    }
    if constexpr (Periodic) {
      KVec<D> shift;
      for (int a = 0; a < D; ++a) shift[a] = image[a][c];
      l += h * shift;
    }
    const double reach = contact_distance[c];
    const double r2 = l.squaredNorm();
    const double distance = std::sqrt(r2);
    double h_p = Dilatant ? plastic[c] : 0.0;
    const bool engaged = Dilatant && (h_p < 0.0 || normal_force[c] > 0.0);
    const bool touch = Dilatant ? reach - distance - h_p > 0.0 : r2 < reach * reach;
    contact::ContactKinematics<D> kin;
    kin.normal = l / distance;
    kin.overlap = touch ? reach - distance : 0.0;
    // A dilated pair may press with its grains apart (h < 0): levers R then, as in sem::contact_geometry.
    const double half_overlap = 0.5 * ((Dilatant && kin.overlap < 0.0) ? 0.0 : kin.overlap);
    const double arm_i = radius[i] - half_overlap, arm_j = radius[j] - half_overlap;
    // In 2D the spin part is written out: the temporary of cross<2> bound to operator-'s reference
    // became an OpenMP simd array, and GCC 12 then vectorized none of the 2D instantiations.
    if constexpr (D == 2) {
      const double spin = arm_i * wi[0] + arm_j * wj[0];
      kin.relative_velocity[0] = (vj[0] - vi[0]) + spin * kin.normal[1];
      kin.relative_velocity[1] = (vj[1] - vi[1]) - spin * kin.normal[0];
    } else {
      kin.relative_velocity = vj - vi - cross<D>(arm_i * wi + arm_j * wj, kin.normal);
    }
    if constexpr (Affine) kin.relative_velocity += grad * l;
    if constexpr (D == 3) kin.twist_angle = 0.5 * dt * (wi + wj).dot(kin.normal);
    else kin.twist_angle = 0.0;

    const contact::ContactParameters par{effective_radius[c], effective_mass[c], mu, zeta, clip};
    double k_t = stiffness[c];
    const contact::ContactOutcome<D> res =
        contact::resolve_contact_with_flow<D, Dilatant>(law, kin, par, dt, ft, k_t, h_p);
    if constexpr (Dilatant) plastic[c] = touch ? h_p : (engaged ? reach - distance : 0.0);
    const KRot<D> m = moment<D>(kin.normal, ft);
    for (int a = 0; a < D; ++a) {
      ft_store[a][c] = touch ? ft[a] : 0.0;
      force[a][c] = touch ? res.force[a] : 0.0;
    }
    for (int a = 0; a < R; ++a) moment_out[a][c] = touch ? m[a] : 0.0;
    normal_force[c] = touch ? res.normal_force : 0.0;
    stiffness[c] = touch ? k_t : 0.0;
    sliding[c] = (touch && res.sliding) ? 1 : 0;
    half_overlap_out[c] = half_overlap;
    damping_out[c] = touch ? res.dissipated_damping : 0.0;
    friction_out[c] = touch ? res.dissipated_friction : 0.0;
  }
  return {lane_sum(damping_out, begin, end), lane_sum(friction_out, begin, end)};
}

template <int D, class Law>
std::array<double, 2> resolve_pairs_dispatch(const Law& law, const KernelContext<D>& k, bool periodic, neighbor::PairList<D>& pairs,
                            PairScratch<D>& out, std::size_t begin, std::size_t end) {
  const PairArrays<D> arr = pair_arrays(k.p, pairs, out);
  const auto h = SmallMat<D>::from(k.h);
  const auto grad = SmallMat<D>::from(k.velocity_gradient);
  const contact::ContactParameters common{0.0, 0.0, k.friction, k.damping, k.clip};
  if (k.dilatant) {
    if (k.affine) return resolve_pairs<D, Law, true, true, true>(law, arr, h, grad, common, k.dt, begin, end);
    return resolve_pairs<D, Law, true, false, true>(law, arr, h, grad, common, k.dt, begin, end);
  }
  if (k.affine) return resolve_pairs<D, Law, true, true, false>(law, arr, h, grad, common, k.dt, begin, end);
  if (periodic) return resolve_pairs<D, Law, true, false, false>(law, arr, h, grad, common, k.dt, begin, end);
  return resolve_pairs<D, Law, false, false, false>(law, arr, h, grad, common, k.dt, begin, end);
}

// The probe pass over pairs that were not touching at the last list build: only the distance, and a
// cleared history where they still do not touch. Their scratch is left alone (only touching pairs'
// is read). Returns how many touch now; touching_flag[c - begin] says which.
template <int D, bool Periodic>
STAIRCASE_MULTIVERSION std::size_t probe_pairs(const PairArrays<D> arr, const SmallMat<D> h, std::size_t begin, std::size_t end,
                        std::uint32_t* __restrict touching_flag) {
  const auto x = arr.x;
  const auto ft_store = arr.ft;
  const auto image = arr.image;
  const std::uint32_t* pi = arr.i;
  const std::uint32_t* pj = arr.j;
  const double* contact_distance = arr.contact_distance;
  double* normal_force = arr.normal_force;
  double* stiffness = arr.stiffness;
  std::uint32_t* sliding = arr.sliding;
  std::size_t count = 0;
#pragma omp simd reduction(+ : count)
  for (std::size_t c = begin; c < end; ++c) {
    const std::uint32_t i = pi[c], j = pj[c];
    KVec<D> l;
    for (int a = 0; a < D; ++a) l[a] = x[a][j] - x[a][i];
    if constexpr (Periodic) {
      KVec<D> shift;
      for (int a = 0; a < D; ++a) shift[a] = image[a][c];
      l += h * shift;
    }
    const double reach = contact_distance[c];
    const bool touch = l.squaredNorm() < reach * reach;
    touching_flag[c - begin] = touch ? 1 : 0;
    count += touch ? 1 : 0;
    for (int a = 0; a < D; ++a) ft_store[a][c] = touch ? ft_store[a][c] : 0.0;
    normal_force[c] = touch ? normal_force[c] : 0.0;
    stiffness[c] = touch ? stiffness[c] : 0.0;
    sliding[c] = touch ? sliding[c] : 0;
  }
  return count;
}

constexpr std::size_t kBlock = 256;  // pairs per block: the unit of work handed to a thread

// Pairs [begin, end) of the idle group: probed, then the few that touch resolved one by one.
template <int D, class Law>
std::array<double, 2> resolve_idle_block(const Law& law, const KernelContext<D>& k, bool periodic,
                                         neighbor::PairList<D>& pairs, PairScratch<D>& out, std::size_t begin,
                                         std::size_t end) {
  const PairArrays<D> arr = pair_arrays(k.p, pairs, out);
  const auto h = SmallMat<D>::from(k.h);
  std::array<std::uint32_t, kBlock> flags;  // 32-bit: a byte column would vectorize 64 pairs at a time
  std::array<double, 2> sums{0.0, 0.0};
  for (std::size_t first = begin; first < end; first += flags.size()) {
    const std::size_t last = std::min(end, first + flags.size());
    const std::size_t touching = periodic ? probe_pairs<D, true>(arr, h, first, last, flags.data())
                                          : probe_pairs<D, false>(arr, h, first, last, flags.data());
    if (touching == 0) continue;
    for (std::size_t c = first; c < last; ++c) {
      if (!flags[c - first]) continue;
      const auto d = resolve_pairs_dispatch<D>(law, k, periodic, pairs, out, c, c + 1);
      sums[0] += d[0];
      sums[1] += d[1];
    }
  }
  return sums;
}

template <int D>
[[gnu::always_inline]] inline void add_to_grain(geometry::Particles<D>& p, std::uint32_t g, const PairScratch<D>& sc,
                                                std::size_t c, bool is_j) {
  const double lever = p.radius[g] - sc.half_overlap[c];
  for (int a = 0; a < D; ++a) p.f[a][g] += is_j ? sc.force[a][c] : -sc.force[a][c];
  for (int a = 0; a < kRotationDofs<D>; ++a) p.torque[a][g] -= lever * sc.moment[a][c];
}

// Resolve, then add each touching pair's force to its grains. Few pairs are scattered in pair order
// by one thread; more are resolved in parallel and then gathered per grain in pair order
// (Incidence), on any number of threads, one included, which adds the same numbers in the same
// order: the trajectory does not depend on the thread count. (A scatter by several threads, each
// onto its own block of grains, was tried: on 2 threads it was about 8 % slower per step than this
// gather. On one thread the gather is about 5 % faster per step than the scatter, 4000 beads.)
template <int D, class Law>
void pair_forces(state::System<D>& s, const Law& law, const KernelContext<D>& k, PairScratch<D>& scratch,
                 double gap_closure) {
  auto& p = s.particles;
  auto& pairs = s.pairs;
  const std::size_t n_pairs = pairs.size();
  scratch.resize(n_pairs);
  const bool periodic = s.cell.any_periodic();
  // Pairs are resolved in fixed blocks whose dissipation sums are added in block order: the energy
  // ledger, like the trajectory, is the same for every thread count. Blocks of the active group
  // (touching at the last build) are resolved in full, blocks of the idle group probed first.
  // Idle pairs beyond probe_end cannot touch (their gap at the build exceeds any closure since): they
  // are skipped, their history was cleared at the build.
  constexpr std::size_t kParallelPairs = 2048;  // below, a parallel region costs more than it saves
  const std::size_t active = std::min(pairs.active, n_pairs);
  // Dilatant: a pair may press with its grains apart (h_p < 0), which no gap at the build bounds;
  // every idle pair is resolved in full (the grouping stays: the gather reads the active group).
  const std::size_t probe_end = k.dilatant ? n_pairs : std::max(active, pairs.probe_end(gap_closure));
  const std::size_t active_blocks = (active + kBlock - 1) / kBlock;
  const std::size_t blocks = active_blocks + (probe_end - active + kBlock - 1) / kBlock;
  std::vector<std::array<double, 2>>& block_sums = scratch.block_dissipation;
  block_sums.assign(blocks, {0.0, 0.0});
  auto resolve_block = [&](std::size_t b) {
    if (b < active_blocks) {
      block_sums[b] = resolve_pairs_dispatch<D>(law, k, periodic, pairs, scratch, b * kBlock,
                                                std::min(active, (b + 1) * kBlock));
    } else {
      const std::size_t first = active + (b - active_blocks) * kBlock;
      const std::size_t last = std::min(probe_end, first + kBlock);
      block_sums[b] = k.dilatant ? resolve_pairs_dispatch<D>(law, k, periodic, pairs, scratch, first, last)
                                 : resolve_idle_block<D>(law, k, periodic, pairs, scratch, first, last);
    }
  };
  // Per grain, forces are added in pair order on every path: active pairs first, without a branch
  // (a pair without force adds +0, which leaves a sum's bits unchanged), then the probed idle pairs
  // that carry a force, a rarely taken branch.
  const double* normal_force = pairs.history.normal_force.data();
  auto add_touching_idle_pairs = [&] {
    for (std::size_t c = active; c < probe_end; ++c) {
      if (normal_force[c] == 0.0) continue;  // not touching: the probe left its scratch as it was
      add_to_grain<D>(p, pairs.i[c], scratch, c, false);
      add_to_grain<D>(p, pairs.j[c], scratch, c, true);
    }
  };
  if (n_pairs < kParallelPairs) {
    for (auto& a : p.f) std::fill(a.begin(), a.end(), 0.0);
    for (auto& a : p.torque) std::fill(a.begin(), a.end(), 0.0);
    for (std::size_t b = 0; b < blocks; ++b) resolve_block(b);
    for (std::size_t c = 0; c < active; ++c) {
      add_to_grain<D>(p, pairs.i[c], scratch, c, false);
      add_to_grain<D>(p, pairs.j[c], scratch, c, true);
    }
  } else {
    const auto& inc = s.neighbors.incidence();
    const std::size_t n = p.size();
    // Each thread resolves a contiguous run of blocks and gathers a contiguous run of grains, the
    // same runs from step to step but for the small moves that even out the measured times
    // (BalancedRanges). Probing an idle pair costs about a quarter of resolving an active one.
    auto block_weight_before = [&](std::size_t b) {
      const double in_active = static_cast<double>(std::min(b * kBlock, active));
      const double in_idle = static_cast<double>(std::min(b * kBlock, probe_end) - std::min(b * kBlock, active));
      return in_active + 0.25 * in_idle;
    };
    auto ends_before = [&](std::size_t g) { return static_cast<double>(inc.offsets[g]); };
    BalancedRanges& by_block = scratch.resolve_ranges;
    BalancedRanges& by_grain = scratch.gather_ranges;
    const int threads = omp_get_max_threads();
    by_block.prepare(threads, blocks, block_weight_before);
    by_grain.prepare(threads, n, ends_before);
#pragma omp parallel
    {
      // A team smaller than asked for (nested or dynamic teams) takes the ranges in turn.
      const int me = omp_get_thread_num(), team = omp_get_num_threads();
      for (int r = me; r < threads; r += team) {
        const double start = omp_get_wtime();
        for (std::size_t b = by_block.begin(r); b < by_block.end(r); ++b) resolve_block(b);
        by_block.record(r, omp_get_wtime() - start);
      }
#pragma omp barrier
      for (int r = me; r < threads; r += team) {
        const double start = omp_get_wtime();
        for (std::size_t g = by_grain.begin(r); g < by_grain.end(r); ++g) {
          // Sums kept in registers, in the same order as the scatter (which starts from zero).
          KVec<D> f = KVec<D>::zero();
          KRot<D> t = KRot<D>::zero();
          const double radius = p.radius[g];
          auto add_pairs = [&](std::uint32_t from, std::uint32_t to, double sign) {
            for (std::uint32_t e = from; e < to; ++e) {
              const std::uint32_t c = inc.entries[e];
              // x + (-y) is x - y to the bit: the same sums as the scatter's.
              for (int a = 0; a < D; ++a) f[a] += sign * scratch.force[a][c];
              const double lever = radius - scratch.half_overlap[c];
              for (int a = 0; a < kRotationDofs<D>; ++a) t[a] -= lever * scratch.moment[a][c];
            }
          };
          add_pairs(inc.offsets[g], inc.first_as_i[g], 1.0);
          add_pairs(inc.first_as_i[g], inc.offsets[g + 1], -1.0);
          for (int a = 0; a < D; ++a) p.f[a][g] = f[a];
          for (int a = 0; a < kRotationDofs<D>; ++a) p.torque[a][g] = t[a];
        }
        by_grain.record(r, omp_get_wtime() - start);
      }
    }
    by_block.rebalance();
    by_grain.rebalance();
  }
  add_touching_idle_pairs();
  for (const auto& sums : block_sums) {
    s.energy.damping_dissipation += sums[0];
    s.energy.friction_dissipation += sums[1];
  }
}

template <int D, class Law>
void wall_forces(state::System<D>& s, const Law& law, const KernelContext<D>& k) {
  auto& p = s.particles;
  auto& walls = s.wall_contacts;
  auto& hist = walls.history;
  s.wall_force_lower.fill(0.0);
  s.wall_force_upper.fill(0.0);
  for (std::size_t c = 0; c < walls.size(); ++c) {
    const std::uint32_t g = walls.particle[c];
    const int axis = walls.wall[c] / 2;
    const bool upper = walls.wall[c] % 2 == 1;
    const double r = p.radius[g];
    const double gap = upper ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
    if (gap >= r) {
      if (hist.tangential_stiffness[c] != 0.0 || hist.normal_force[c] != 0.0) hist.clear_entry(c);
      continue;
    }
    contact::ContactKinematics<D> kin;
    kin.normal = Vec<D>::Unit(axis) * (upper ? 1.0 : -1.0);
    kin.overlap = r - gap;
    const Vec<D> x = p.position(g);
    Vec<D> v_grain = p.velocity(g);
    if (k.affine) v_grain += k.velocity_gradient * x;
    const Vec<D> v_wall = upper ? Vec<D>(Vec<D>::Unit(axis) * s.cell.h_dot(axis, axis)) : Vec<D>(Vec<D>::Zero());
    const RotVec<D> w = p.spin(g);
    kin.relative_velocity = v_wall - v_grain - cross<D>(KRot<D>(r * w), kin.normal).eigen();
    if constexpr (D == 3) kin.twist_angle = 0.5 * k.dt * w.dot(kin.normal.eigen());
    else kin.twist_angle = 0.0;
    const contact::ContactParameters par{r, p.mass[g], s.contact.wall_friction_coefficient, k.damping, k.clip};
    KVec<D> ft = hist.tangential(c);
    const contact::ContactOutcome<D> out =
        contact::resolve_contact<D>(law, kin, par, k.dt, ft, hist.tangential_stiffness[c]);
    hist.set_tangential(c, ft);
    hist.normal_force[c] = out.normal_force;
    hist.sliding[c] = out.sliding ? 1 : 0;
    const KRot<D> torque = -r * moment<D>(kin.normal, ft);
    for (int a = 0; a < D; ++a) p.f[a][g] -= out.force[a];
    for (int a = 0; a < kRotationDofs<D>; ++a) p.torque[a][g] += torque[a];
    (upper ? s.wall_force_upper : s.wall_force_lower)[axis] += out.normal_force;
    s.energy.damping_dissipation += out.dissipated_damping;
    s.energy.friction_dissipation += out.dissipated_friction;
  }
}

template <int D>
PairScratch<D>& scratch_for() {
  static thread_local PairScratch<D> scratch;
  return scratch;
}

}  // namespace

template <int D>
void compute_forces(state::System<D>& s) {
  compute_forces(s, s.neighbors.gap_closure(s.particles, s.cell));
}

template <int D>
void compute_forces(state::System<D>& s, double gap_closure) {
  auto& p = s.particles;  // forces are set by pair_forces (zeroed, or written whole by the gather)
  KernelContext<D> k{p, s.cell.h, s.cell.affine_velocity_gradient(), false, s.time_step,
                     s.contact.friction_coefficient, s.contact.damping_ratio, s.contact.clip_attraction};
  k.affine = k.velocity_gradient.squaredNorm() > 0.0;
  k.dilatant = s.contact.associated_sliding;
  if (k.dilatant && s.cell.any_walls())
    throw std::invalid_argument("associated sliding in the dynamics' kernel needs a fully periodic cell (grain pairs only)");
  std::visit(
      [&](const auto& law) {
        pair_forces<D>(s, law, k, scratch_for<D>(), gap_closure);
        wall_forces<D>(s, law, k);
      },
      s.contact.elastic);
  s.stress_current = false;
}

template <int D>
void evaluate_forces(state::System<D>& s) {
  const double dt = s.time_step;
  s.time_step = 0.0;
  compute_forces(s);
  s.time_step = dt;
}

template <int D>
Mat<D> love_weber_stress(const state::System<D>& s) {
  const auto& p = s.particles;
  Mat<D> sum = Mat<D>::Zero();
  const auto& pairs = s.pairs;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const double fn = pairs.history.normal_force[c];
    const Vec<D> ft = pairs.history.tangential(c);
    if (fn == 0.0 && ft.squaredNorm() == 0.0) continue;
    const std::uint32_t i = pairs.i[c], j = pairs.j[c];
    const Vec<D> l = p.position(j) - p.position(i) + s.cell.h * pairs.image_vector(c);
    const Vec<D> f = fn * l.normalized() + ft;
    sum += f * l.transpose();
  }
  const auto& walls = s.wall_contacts;
  for (std::size_t c = 0; c < walls.size(); ++c) {
    const double fn = walls.history.normal_force[c];
    if (fn == 0.0) continue;
    const std::uint32_t g = walls.particle[c];
    const int axis = walls.wall[c] / 2;
    const Vec<D> n = Vec<D>::Unit(axis) * (walls.wall[c] % 2 == 1 ? 1.0 : -1.0);
    const Vec<D> f = fn * n + walls.history.tangential(c);
    // Lever: from the centre to the wall plane (R - h), where the wall's reaction acts; the branch
    // vectors of a chain of grains from wall to wall then add up to the cell length, and in
    // equilibrium sigma_kk equals the wall stress exactly.
    const double gap = walls.wall[c] % 2 == 1 ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
    sum += f * (gap * n).transpose();
  }
  for (std::size_t g = 0; g < p.size(); ++g) {
    const Vec<D> v = p.velocity(g);
    sum += p.mass[g] * v * v.transpose();
  }
  return sum / s.cell.volume();
}

template <int D>
double grain_kinetic_energy(const state::System<D>& s) {
  const auto& p = s.particles;
  double e = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g)
    e += 0.5 * (p.mass[g] * p.velocity(g).squaredNorm() + p.inertia[g] * p.spin(g).squaredNorm());
  return e;
}

template <int D>
double boundary_kinetic_energy(const state::System<D>& s) {
  double e = 0.0;
  for (int a = 0; a < D; ++a)
    if (s.cell.driver[a].control == geometry::AxisControl::stress)
      e += 0.5 * s.cell.driver[a].mass * s.cell.h_dot(a, a) * s.cell.h_dot(a, a);
  return e;
}

template <int D>
double elastic_energy(const state::System<D>& s) {
  const auto& p = s.particles;
  double e = 0.0;
  std::visit(
      [&](const auto& law) {
        // The springs' overlap h - h_p, and the kernel's test of touch: h_p is nonzero only under
        // associated sliding, whose dilation lets a pair press with its grains apart (h < 0).
        auto add = [&](const neighbor::ContactHistory<D>& hist, std::size_t c, double overlap, double r_eff) {
          const double elastic_overlap = overlap - hist.plastic_overlap[c];
          if (elastic_overlap <= 0.0) return;
          e += law.normal_energy(elastic_overlap, r_eff);
          const double kt = hist.tangential_stiffness[c];
          if (kt > 0.0) e += 0.5 * hist.tangential(c).squaredNorm() / kt;
        };
        for (std::size_t c = 0; c < s.pairs.size(); ++c) {
          const std::uint32_t i = s.pairs.i[c], j = s.pairs.j[c];
          const Vec<D> l = p.position(j) - p.position(i) + s.cell.h * s.pairs.image_vector(c);
          const double ri = p.radius[i], rj = p.radius[j];
          add(s.pairs.history, c, ri + rj - l.norm(), ri * rj / (ri + rj));
        }
        for (std::size_t c = 0; c < s.wall_contacts.size(); ++c) {
          const std::uint32_t g = s.wall_contacts.particle[c];
          const int axis = s.wall_contacts.wall[c] / 2;
          const bool upper = s.wall_contacts.wall[c] % 2 == 1;
          const double gap = upper ? s.cell.h(axis, axis) - p.x[axis][g] : p.x[axis][g];
          add(s.wall_contacts.history, c, p.radius[g] - gap, p.radius[g]);
        }
      },
      s.contact.elastic);
  return e;
}

template void compute_forces(state::System<2>&);
template void compute_forces(state::System<3>&);
template void compute_forces(state::System<2>&, double);
template void compute_forces(state::System<3>&, double);
template void evaluate_forces(state::System<2>&);
template void evaluate_forces(state::System<3>&);
template Mat<2> love_weber_stress(const state::System<2>&);
template Mat<3> love_weber_stress(const state::System<3>&);
template double grain_kinetic_energy(const state::System<2>&);
template double grain_kinetic_energy(const state::System<3>&);
template double boundary_kinetic_energy(const state::System<2>&);
template double boundary_kinetic_energy(const state::System<3>&);
template double elastic_energy(const state::System<2>&);
template double elastic_energy(const state::System<3>&);

}  // namespace staircase::dynamics
