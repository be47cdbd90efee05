#include "staircase/limit/limit_analysis.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <ClpSimplex.hpp>
#include <ClpSolve.hpp>
#include <fmt/format.h>

namespace staircase::limit {
namespace {

using Clock = std::chrono::steady_clock;
// q / P beyond which the network is said to carry any deviator.
constexpr double kUnboundedQ = 1e4;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// Processor time of this process: the measure that a machine shared with other jobs does not inflate.
double cpu_seconds_since(std::clock_t t0) { return static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC; }

// Orthonormal tangent basis of a 3D normal (as in the stiffness assembly).
std::pair<Vec<3>, Vec<3>> tangent_basis(const Vec<3>& n) {
  const Vec<3> helper = std::abs(n[0]) < 0.9 ? Vec<3>::UnitX() : Vec<3>::UnitY();
  const Vec<3> t1 = n.cross(helper).normalized();
  return {t1, n.cross(t1)};
}

// The generators of contact c's admissible forces: the cone's two edges (2D), the pyramid's edges
// (3D), or the normal alone (frictionless contact).
template <int D>
std::vector<Vec<D>> generators(const Vec<D>& n, double mu, int faces, bool circumscribed) {
  if (mu == 0.0) return {n};
  if constexpr (D == 2) {
    const Vec<2> t(-n[1], n[0]);
    return {n + mu * t, n - mu * t};
  } else {
    const auto [t1, t2] = tangent_basis(n);
    const double radius = circumscribed ? mu / std::cos(std::numbers::pi / faces) : mu;
    std::vector<Vec<3>> g;
    for (int m = 0; m < faces; ++m) {
      const double angle = 2.0 * std::numbers::pi * m / faces;
      g.push_back(n + radius * (std::cos(angle) * t1 + std::sin(angle) * t2));
    }
    return g;
  }
}

// What each DOF row stands for, to scale the LP (forces in units of P a^(d-1)) and its residual.
enum class RowKind : std::uint8_t { translation, rotation, wall, strain };

}  // namespace

template <int D>
void complete_load_dofs(const state::System<D>& s, sem::ContactNetwork<D>& net, bool orthogonal_cell) {
  if (s.cell.all_walled()) {
    for (int k = 0; k < D; ++k)
      if (net.dofs.wall[k] < 0) net.dofs.wall[k] = net.dofs.size++;
    return;
  }
  if (s.cell.any_walls()) throw std::invalid_argument("limit analysis: the cell must be all walls or all periodic");
  if (net.dofs.strain < 0 || (net.dofs.strains > D) == orthogonal_cell) {
    sem::NetworkOptions options;
    options.strain_dofs = true;
    options.shear_strain_dofs = !orthogonal_cell;
    options.pin_translation = true;
    sem::number_dofs(s, net, options);
  }
}

template <int D>
sem::ContactNetwork<D> limit_network(const state::System<D>& s) {
  sem::NetworkOptions options;
  if (!s.cell.any_walls()) {
    options.strain_dofs = true;
    options.pin_translation = true;
  }
  sem::ContactNetwork<D> net = sem::build_network(s, options);
  complete_load_dofs(s, net);
  return net;
}

template <int D>
LimitResult<D> limit_analysis(const state::System<D>& s, sem::ContactNetwork<D> net, const LimitDef& def) {
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  if (!(def.pressure > 0.0)) throw std::invalid_argument("limit analysis: the pressure P must be > 0");
  if (D == 3 && def.pyramid_faces < 3) throw std::invalid_argument("limit analysis: the pyramid needs at least 3 faces");
  complete_load_dofs(s, net, def.orthogonal_cell);
  const auto& dofs = net.dofs;
  const double a = 2.0 * s.particles.largest_radius();
  const double unit_force = def.pressure * std::pow(a, D - 1);
  const double volume = s.cell.volume();

  // Row kinds and scales: a row k of the LP is sum_c (c_k . g) lambda * scale_k = rhs_k.
  std::vector<RowKind> kind(dofs.size, RowKind::translation);
  std::vector<double> scale(dofs.size, 1.0), rhs(dofs.size, 0.0);
  for (std::size_t g = 0; g < s.particles.size(); ++g)
    if (const int rot = dofs.rotation[g]; rot >= 0)
      for (int r = 0; r < kRotationDofs<D>; ++r) {
        kind[rot + r] = RowKind::rotation;
        scale[rot + r] = 1.0 / a;
      }
  int axial_row = -1;
  for (int k = 0; k < D; ++k) {
    if (dofs.wall[k] < 0) continue;
    kind[dofs.wall[k]] = RowKind::wall;
    scale[dofs.wall[k]] = std::pow(a, D - 1) / s.cell.face_area(k);
    rhs[dofs.wall[k]] = 1.0;  // sigma_k A_k / (P A_k), the q part on the axial row
    if (k == D - 1) axial_row = dofs.wall[k];
  }
  if (dofs.strain >= 0) {
    for (int e = 0; e < dofs.strains; ++e) {
      kind[dofs.strain + e] = RowKind::strain;
      scale[dofs.strain + e] = std::pow(a, D - 1) / volume;
      rhs[dofs.strain + e] = e < D ? 1.0 : 0.0;  // normal stresses P, shear stresses 0
    }
    axial_row = dofs.strain + D - 1;
  }
  if (axial_row < 0) throw std::invalid_argument("limit analysis: no axial load DOF (mobile wall or strain)");

  // Columns in compressed sparse form: q/P first, then the generators of each contact.
  std::vector<CoinBigIndex> start{0};
  std::vector<int> index{axial_row};
  std::vector<double> value{-1.0};
  start.push_back(1);
  std::vector<std::size_t> first_column(net.size() + 1, 1);
  std::vector<std::vector<Vec<D>>> contact_generators(net.size());
  std::vector<sem::ContactGeometry<D>> geometry;
  geometry.reserve(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    geometry.push_back(sem::contact_geometry(s, net, c));
    first_column[c] = start.size() - 1;
    if (net.status[c] == sem::ContactStatus::open) continue;  // an open contact carries nothing
    const sem::ContactTerms<D> terms = sem::contact_terms(net, c, geometry[c]);
    contact_generators[c] = generators<D>(geometry[c].normal, net.friction[c], def.pyramid_faces, def.circumscribed);
    for (const Vec<D>& g : contact_generators[c]) {
      const std::size_t column_start = index.size();
      for (int t = 0; t < terms.count; ++t) {
        const double v = terms.coefficient[t].dot(g) * scale[terms.dof[t]];
        bool merged = false;  // a grain touching its own periodic image: one row, summed
        for (std::size_t e = column_start; e < index.size(); ++e)
          if (index[e] == terms.dof[t]) {
            value[e] += v;
            merged = true;
          }
        if (!merged) {
          index.push_back(terms.dof[t]);
          value.push_back(v);
        }
      }
      start.push_back(static_cast<CoinBigIndex>(index.size()));
    }
  }
  first_column[net.size()] = start.size() - 1;
  const int columns = static_cast<int>(start.size() - 1);
  const int rows = dofs.size;
  std::vector<double> lower(columns, 0.0), upper(columns, COIN_DBL_MAX), objective(columns, 0.0);
  lower[0] = -COIN_DBL_MAX;
  upper[0] = kUnboundedQ;  // the barrier does not prove unboundedness: a bound that no packing reaches does
  objective[0] = 1.0;

  LimitResult<D> out;
  out.rows = rows;
  out.columns = columns;
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(columns, rows, start.data(), index.data(), value.data(), lower.data(), upper.data(),
                    objective.data(), rhs.data(), rhs.data());
  model.setOptimizationDirection(-1.0);  // maximize q
  const auto solve_start = Clock::now();
  const std::clock_t solve_cpu = std::clock();
  // Interior point (Clp's barrier) then crossover to an optimal vertex: on these highly degenerate
  // LPs (many optimal force sets, h > 0) the simplex methods took 20 times longer (1024 disks:
  // dual 11.9 s, primal 10 s, barrier 0.5 s); the crossover gives a basic solution, in which a
  // contact is exactly at the limit or not.
  ClpSolve options;
  options.setSolveType(ClpSolve::useBarrier);
  model.initialSolve(options);
  out.solve_seconds = seconds_since(solve_start);
  out.solve_cpu_seconds = cpu_seconds_since(solve_cpu);

  if (model.isProvenPrimalInfeasible()) {
    out.status = LimitStatus::infeasible;
    out.reason = "no admissible forces balance the lateral stress P on this network";
  } else if (model.isProvenDualInfeasible()) {
    out.status = LimitStatus::unbounded;
    out.reason = "unbounded: admissible forces balance any deviator (a column of contacts spans the axial walls)";
  } else if (!model.isProvenOptimal()) {
    out.status = LimitStatus::failed;
    out.reason = fmt::format("the LP solver stopped with status {}", model.status());
  } else if (model.primalColumnSolution()[0] >= (1.0 - 1e-6) * kUnboundedQ) {
    out.status = LimitStatus::unbounded;
    out.reason = fmt::format("unbounded: admissible forces balance q / P = {:g} (a column of contacts spans the axial walls)",
                             kUnboundedQ);
  } else {
    out.status = LimitStatus::optimal;
    out.reason = "optimal";
  }

  const double* lambda = model.primalColumnSolution();
  const bool have_forces = out.status == LimitStatus::optimal;
  out.q_u = have_forces ? lambda[0] * def.pressure : 0.0;
  out.force.assign(net.size(), Vec<D>::Zero());
  out.normal_force.assign(net.size(), 0.0);
  out.tangential_force.assign(net.size(), 0.0);
  out.at_limit.assign(net.size(), false);
  if (have_forces) {
    Eigen::VectorXd residual = Eigen::VectorXd::Zero(rows);
    for (std::size_t c = 0; c < net.size(); ++c) {
      const auto& g = contact_generators[c];
      const Vec<D>& n = geometry[c].normal;
      Vec<D> f = Vec<D>::Zero();
      double largest = 0.0, smallest = COIN_DBL_MAX;
      for (std::size_t m = 0; m < g.size(); ++m) {
        const double l = lambda[first_column[c] + m];
        f += l * g[m];
        largest = std::max(largest, l);
        smallest = std::min(smallest, l);
      }
      f *= unit_force;
      out.force[c] = f;
      const double f_n = f.dot(n);
      out.normal_force[c] = f_n;
      const Vec<D> f_t = f - f_n * n;
      if constexpr (D == 2) out.tangential_force[c] = f_t.dot(Vec<2>(-n[1], n[0]));
      else out.tangential_force[c] = f_t.norm();
      if (g.empty() || !(largest > 0.0)) {
        ++out.unloaded_contacts;
        continue;
      }
      const double mu = net.friction[c];
      if (mu > 0.0) {
        // On the boundary: 2D, |F_T| = mu F_N; 3D, the force on a face of the pyramid, whose inner
        // radius is mu cos(pi / M).
        double reach = 0.0;
        if constexpr (D == 2) {
          reach = std::abs(out.tangential_force[c]) / (mu * f_n);
        } else {
          const auto [t1, t2] = tangent_basis(n);
          const int faces = def.pyramid_faces;
          for (int m = 0; m < faces; ++m) {
            const double angle = 2.0 * std::numbers::pi * (m + 0.5) / faces;
            const Vec<3> outward = std::cos(angle) * t1 + std::sin(angle) * t2;
            const double inner = def.circumscribed ? mu : mu * std::cos(std::numbers::pi / faces);
            reach = std::max(reach, f_t.dot(outward) / (inner * f_n));
          }
        }
        out.at_limit[c] = reach >= 1.0 - def.limit_tolerance;
        if (out.at_limit[c]) ++out.limit_contacts;
      }
      const sem::ContactTerms<D> terms = sem::contact_terms(net, c, geometry[c]);
      for (int t = 0; t < terms.count; ++t) residual[terms.dof[t]] += terms.coefficient[t].dot(f);
    }
    // The load, and the normalization of each row to its unit.
    for (int k = 0; k < rows; ++k) {
      double unit = unit_force;
      if (kind[k] == RowKind::rotation) unit = unit_force * a;
      if (kind[k] == RowKind::wall || kind[k] == RowKind::strain) {
        unit = unit_force / scale[k];  // P A_a or P V
        residual[k] -= unit * (rhs[k] + (k == axial_row ? out.q_u / def.pressure : 0.0));
      }
      out.residual = std::max(out.residual, std::abs(residual[k]) / unit);
    }
  }
  out.network = std::move(net);
  out.seconds = seconds_since(t0);
  out.cpu_seconds = cpu_seconds_since(cpu0);
  return out;
}

template <int D>
LimitResult<D> limit_analysis(const state::System<D>& s, const LimitDef& def) {
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  auto out = limit_analysis<D>(s, limit_network(s), def);
  out.seconds = seconds_since(t0);
  out.cpu_seconds = cpu_seconds_since(cpu0);
  return out;
}

template void complete_load_dofs(const state::System<2>&, sem::ContactNetwork<2>&, bool);
template void complete_load_dofs(const state::System<3>&, sem::ContactNetwork<3>&, bool);
template sem::ContactNetwork<2> limit_network(const state::System<2>&);
template sem::ContactNetwork<3> limit_network(const state::System<3>&);
template LimitResult<2> limit_analysis(const state::System<2>&, sem::ContactNetwork<2>, const LimitDef&);
template LimitResult<3> limit_analysis(const state::System<3>&, sem::ContactNetwork<3>, const LimitDef&);
template LimitResult<2> limit_analysis(const state::System<2>&, const LimitDef&);
template LimitResult<3> limit_analysis(const state::System<3>&, const LimitDef&);

}  // namespace staircase::limit
