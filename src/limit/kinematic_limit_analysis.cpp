#include "staircase/limit/kinematic_limit_analysis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <ClpSimplex.hpp>
#include <ClpSolve.hpp>
#include <CoinPackedMatrix.hpp>
#include <fmt/format.h>

namespace staircase::limit {
namespace {

using Clock = std::chrono::steady_clock;
// Every velocity is boxed at this many times the axial rate: the barrier is several times faster
// than with free columns. A mechanism in which a load DOF (the objective's only terms) reaches the
// box takes power from the loads without limit: the statics have no admissible forces.
constexpr double kUnboundedVelocity = 1e6;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double cpu_seconds_since(std::clock_t t0) { return static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC; }

// The directions d of the flow rule du . d >= 0: the edges n + mu e_m of the cone (2D: e = +-t) or
// of the pyramid, whose dual cone is the set of admissible relative velocities. 3D: the pyramid of
// limit_analysis.cpp, the same tangent basis and angles, so that the two LPs are dual to each other.
template <int D>
std::vector<Vec<D>> flow_directions(const Vec<D>& n, double mu, int faces, bool circumscribed) {
  if (mu == 0.0) return {n};  // frictionless: only separation is constrained, slip is free
  if constexpr (D == 2) {
    const Vec<2> t(-n[1], n[0]);
    return {n + mu * t, n - mu * t};
  } else {
    const Vec<3> helper = std::abs(n[0]) < 0.9 ? Vec<3>::UnitX() : Vec<3>::UnitY();
    const Vec<3> t1 = n.cross(helper).normalized();
    const Vec<3> t2 = n.cross(t1);
    const double radius = circumscribed ? mu / std::cos(std::numbers::pi / faces) : mu;
    std::vector<Vec<3>> d;
    for (int m = 0; m < faces; ++m) {
      const double angle = 2.0 * std::numbers::pi * m / faces;
      d.push_back(n + radius * (std::cos(angle) * t1 + std::sin(angle) * t2));
    }
    return d;
  }
}

}  // namespace

template <int D>
KinematicLimitResult<D> kinematic_limit_analysis(const state::System<D>& s, sem::ContactNetwork<D> net,
                                                 const LimitDef& def) {
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  if (!(def.pressure > 0.0)) throw std::invalid_argument("kinematic limit analysis: the pressure P must be > 0");
  if (D == 3 && def.pyramid_faces < 3)
    throw std::invalid_argument("kinematic limit analysis: the pyramid needs at least 3 faces");
  complete_load_dofs(s, net, def.orthogonal_cell);
  const auto& dofs = net.dofs;
  const double a = 2.0 * s.particles.largest_radius();
  const double volume = s.cell.volume();
  const int columns = dofs.size;

  // Velocity unknowns x_k, U_k = reference_k x_k: translations and walls in units of a, rotations
  // in radians, strain rates in units of a / V^(1/d) (the rate that moves the cell's faces by a).
  // Load per unit P on each load DOF (A_a on a wall, V on a normal strain, 0 on a shear).
  std::vector<double> reference(columns, a), load(columns, 0.0);
  for (std::size_t g = 0; g < s.particles.size(); ++g)
    if (const int rot = dofs.rotation[g]; rot >= 0)
      for (int r = 0; r < kRotationDofs<D>; ++r) reference[rot + r] = 1.0;
  int axial = -1;
  for (int k = 0; k < D; ++k)
    if (dofs.wall[k] >= 0) {
      load[dofs.wall[k]] = s.cell.face_area(k);
      if (k == D - 1) axial = dofs.wall[k];
    }
  if (dofs.strain >= 0) {
    for (int e = 0; e < dofs.strains; ++e) {
      reference[dofs.strain + e] = a / std::pow(volume, 1.0 / D);
      load[dofs.strain + e] = e < D ? volume : 0.0;
    }
    axial = dofs.strain + D - 1;
  }
  if (axial < 0) throw std::invalid_argument("kinematic limit analysis: no axial load DOF (mobile wall or strain)");

  // Objective: q_u / P = sum_k load_k U_k / (load_axial |U_axial|), the axial rate fixed at x = -1.
  const double power_unit = load[axial] * reference[axial];
  std::vector<double> objective(columns, 0.0), lower(columns, -kUnboundedVelocity), upper(columns, kUnboundedVelocity);
  std::vector<int> load_dofs;
  for (int k = 0; k < columns; ++k) {
    objective[k] = load[k] * reference[k] / power_unit;
    if ((dofs.strain >= 0 && k >= dofs.strain && k < dofs.strain + dofs.strains) ||
        std::find(dofs.wall.begin(), dofs.wall.end(), k) != dofs.wall.end())
      load_dofs.push_back(k);
  }

  // Rows: the flow rule du . d >= 0 of each contact and direction, du / a = sum_k (c_k . d) x_k
  // reference_k / a (a grain touching its own periodic image: one entry, summed).
  std::vector<CoinBigIndex> start{0};
  std::vector<int> index, length;
  std::vector<double> value;
  std::vector<sem::ContactGeometry<D>> geometry;
  std::vector<std::vector<Vec<D>>> directions(net.size());
  geometry.reserve(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    geometry.push_back(sem::contact_geometry(s, net, c));
    if (net.status[c] == sem::ContactStatus::open) continue;  // an open contact constrains nothing
    const sem::ContactTerms<D> terms = sem::contact_terms(net, c, geometry[c]);
    directions[c] = flow_directions<D>(geometry[c].normal, net.friction[c], def.pyramid_faces, def.circumscribed);
    for (const Vec<D>& d : directions[c]) {
      const std::size_t row_start = index.size();
      for (int t = 0; t < terms.count; ++t) {
        const int k = terms.dof[t];
        const double v = terms.coefficient[t].dot(d) * reference[k] / a;
        bool merged = false;
        for (std::size_t e = row_start; e < index.size(); ++e)
          if (index[e] == k) {
            value[e] += v;
            merged = true;
          }
        if (!merged) {
          index.push_back(k);
          value.push_back(v);
        }
      }
      length.push_back(static_cast<int>(index.size() - row_start));
      start.push_back(static_cast<CoinBigIndex>(index.size()));
    }
  }
  const int rows = static_cast<int>(length.size());
  // A velocity that no row constrains (a grain's rotation when all its contacts are frictionless)
  // is arbitrary: 0, rather than the box where the vertex solution would leave it.
  std::vector<bool> constrained(columns, false);
  for (int k : index) constrained[k] = true;
  for (int k = 0; k < columns; ++k)
    if (!constrained[k] && objective[k] == 0.0) lower[k] = upper[k] = 0.0;
  lower[axial] = upper[axial] = -1.0;
  const std::vector<double> row_lower(rows, 0.0), row_upper(rows, COIN_DBL_MAX);

  KinematicLimitResult<D> out;
  out.rows = rows;
  out.columns = columns;
  const CoinPackedMatrix matrix(false, columns, rows, static_cast<CoinBigIndex>(value.size()), value.data(),
                                index.data(), start.data(), length.data());
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(matrix, lower.data(), upper.data(), objective.data(), row_lower.data(), row_upper.data());
  model.setOptimizationDirection(1.0);  // minimize the power of the confinement
  const auto solve_start = Clock::now();
  const std::clock_t solve_cpu = std::clock();
  // As the static LP: barrier, then crossover to a vertex (the simplex methods are slow on these
  // degenerate LPs; docs/theory.md 12).
  ClpSolve options;
  options.setSolveType(ClpSolve::useBarrier);
  model.initialSolve(options);
  out.solve_seconds = seconds_since(solve_start);
  out.solve_cpu_seconds = cpu_seconds_since(solve_cpu);

  const double* x = model.primalColumnSolution();
  double largest = 0.0;
  if (model.isProvenOptimal())
    for (int k : load_dofs) largest = std::max(largest, std::abs(x[k]));
  if (model.isProvenPrimalInfeasible()) {
    out.status = LimitStatus::unbounded;
    out.reason = "unbounded: no admissible mechanism compresses the axial walls (a column of contacts spans them)";
  } else if (model.isProvenDualInfeasible()) {
    out.status = LimitStatus::infeasible;
    out.reason = "a mechanism takes power from the lateral stress P without limit (no admissible forces balance it)";
  } else if (!model.isProvenOptimal()) {
    out.status = LimitStatus::failed;
    out.reason = fmt::format("the LP solver stopped with status {}", model.status());
  } else if (largest >= (1.0 - 1e-6) * kUnboundedVelocity) {
    out.status = LimitStatus::infeasible;
    out.reason = fmt::format("a mechanism moves a wall (or strains the cell) {:g} times as fast as the axial one and "
                             "takes power from the loads (no admissible forces balance P)", kUnboundedVelocity);
  } else {
    out.status = LimitStatus::optimal;
    out.reason = "optimal";
  }

  out.velocity = Eigen::VectorXd::Zero(columns);
  if (out.status == LimitStatus::optimal) {
    double q = 0.0;
    for (int k = 0; k < columns; ++k) {
      q += objective[k] * x[k];
      out.velocity[k] = x[k] * reference[k] / reference[axial];  // per unit |U_axial|
    }
    out.q_u = q * def.pressure;
    // The flow rule on the recovered velocities, and the contacts that move (above the rounding of
    // the solve, relative to the axial rate).
    const double moving = 1e-9;
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (directions[c].empty()) continue;
      const sem::ContactTerms<D> terms = sem::contact_terms(net, c, geometry[c]);
      Vec<D> du = Vec<D>::Zero();
      for (int t = 0; t < terms.count; ++t) du += terms.coefficient[t] * out.velocity[terms.dof[t]];
      if (dofs.strain >= 0) du /= a;  // 3D: in units of a e_dd (2D: of the axial wall's velocity)
      double smallest = std::numeric_limits<double>::max(), largest_rate = 0.0;
      for (const Vec<D>& d : directions[c]) {
        smallest = std::min(smallest, du.dot(d));
        largest_rate = std::max(largest_rate, std::abs(du.dot(d)));
      }
      out.flow_violation = std::max(out.flow_violation, -smallest);
      if (largest_rate > moving || du.norm() > moving) ++out.moving_contacts;
    }
  }
  out.seconds = seconds_since(t0);
  out.cpu_seconds = cpu_seconds_since(cpu0);
  return out;
}

template <int D>
KinematicLimitResult<D> kinematic_limit_analysis(const state::System<D>& s, const LimitDef& def) {
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  auto out = kinematic_limit_analysis<D>(s, limit_network(s), def);
  out.seconds = seconds_since(t0);
  out.cpu_seconds = cpu_seconds_since(cpu0);
  return out;
}

template <int D>
double duality_gap(const LimitResult<D>& statics, const KinematicLimitResult<D>& kinematics) {
  if (statics.status != LimitStatus::optimal || kinematics.status != LimitStatus::optimal)
    return std::numeric_limits<double>::quiet_NaN();
  return std::abs(statics.q_u - kinematics.q_u) / std::abs(statics.q_u);
}

template KinematicLimitResult<2> kinematic_limit_analysis(const state::System<2>&, sem::ContactNetwork<2>,
                                                          const LimitDef&);
template KinematicLimitResult<3> kinematic_limit_analysis(const state::System<3>&, sem::ContactNetwork<3>,
                                                          const LimitDef&);
template KinematicLimitResult<2> kinematic_limit_analysis(const state::System<2>&, const LimitDef&);
template KinematicLimitResult<3> kinematic_limit_analysis(const state::System<3>&, const LimitDef&);
template double duality_gap(const LimitResult<2>&, const KinematicLimitResult<2>&);
template double duality_gap(const LimitResult<3>&, const KinematicLimitResult<3>&);

}  // namespace staircase::limit
