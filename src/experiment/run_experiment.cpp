#include "staircase/experiment/run_experiment.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <optional>

#include <Eigen/Eigenvalues>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "staircase/analysis/state_measures.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/curve_table.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/analysis/bulk_measures.hpp"
#include "staircase/experiment/progress_line.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/io/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/io/lammps_data.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/io/system_builder.hpp"
#include "staircase/io/vtk_writer.hpp"

namespace staircase::experiment {
namespace {

using Clock = std::chrono::steady_clock;

template <int D>
nlohmann::json matrix_json(const Mat<D>& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) out.push_back(m(a, b));
  return out;
}

template <int D>
nlohmann::json vector_json(const Vec<D>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int a = 0; a < D; ++a) out.push_back(v[a]);
  return out;
}

template <int D>
double mean_grain_mass(const dynamics::System<D>& s) {
  double m = 0.0;
  for (double x : s.particles.mass) m += x;
  return m / static_cast<double>(s.particles.size());
}

template <int D>
nlohmann::json summary_of(dynamics::System<D>& s, const analysis::StateMeasures<D>& m, const io::Config& c,
                          double pressure) {
  const double a = io::largest_diameter(s);
  nlohmann::json j;
  j["dim"] = D;
  j["n"] = s.particles.size();
  j["phi"] = m.solid_fraction;
  j["z"] = m.coordination.z;
  j["z_star"] = m.coordination.z_star;
  j["rattler_fraction"] = m.coordination.rattler_fraction;
  const auto bulk = analysis::bulk_measures(s, m.coordination, a);
  j["phi_bulk"] = bulk.solid_fraction;
  j["z_bulk"] = bulk.z;
  j["z_star_bulk"] = bulk.z_star;
  j["rattler_fraction_bulk"] = bulk.rattler_fraction;
  j["bulk_grains"] = bulk.grains;
  j["pressure"] = m.mean_stress;
  {
    // Deviation from isotropy: spread of the principal stresses over the mean (0 when isotropic).
    const Eigen::SelfAdjointEigenSolver<Mat<D>> principal(m.love_weber);
    const double p = m.love_weber.trace() / D;
    j["stress_anisotropy"] = p != 0.0 ? (principal.eigenvalues().maxCoeff() - principal.eigenvalues().minCoeff()) / p : 0.0;
  }
  j["reference_pressure"] = pressure;
  j["stress"] = matrix_json<D>(m.love_weber);
  j["axis_stress"] = vector_json<D>(m.axis_stress);
  if (s.cell.any_walls()) {
    nlohmann::json walls;
    for (int k = 0; k < D; ++k)
      if (s.cell.walled(k)) walls[std::string(1, "xyz"[k])] = m.axis_stress[k];
    j["wall_stress"] = walls;
  }
  j["q_over_p"] = m.deviator / pressure;
  j["strain"] = vector_json<D>(m.strain);
  j["eps_v"] = m.volumetric_strain;
  j["kappa"] = analysis::stiffness_number(s.contact, D, pressure, a);
  j["contact_law"] = std::holds_alternative<contact::LinearSpring>(s.contact.elastic) ? "linear" : "hertz_mindlin";
  j["friction"] = s.contact.friction_coefficient;
  j["grain_contacts"] = m.coordination.grain_contacts;
  j["wall_contacts"] = m.coordination.wall_contacts;
  j["sliding_fraction"] = m.coordination.sliding_fraction;
  j["kinetic_energy"] = m.kinetic_energy;
  j["elastic_energy"] = m.elastic_energy;
  j["energy"] = {{"boundary_work", s.energy.boundary_work},
                 {"damping_dissipation", s.energy.damping_dissipation},
                 {"friction_dissipation", s.energy.friction_dissipation},
                 {"boundary_dissipation", s.energy.boundary_dissipation},
                 {"relaxation_dissipation", s.energy.relaxation_dissipation},
                 {"boundary_kinetic", dynamics::boundary_kinetic_energy(s)}};
  j["max_force"] = m.equilibrium.max_force;
  j["max_torque"] = m.equilibrium.max_torque;
  j["stress_error"] = m.equilibrium.stress_error;
  j["in_equilibrium"] = m.equilibrium.satisfied;
  j["tolerance"] = c.real("test.tolerance");
  j["time_step"] = s.time_step;
  j["time"] = s.time;
  j["steps"] = s.steps;
  j["neighbor_builds"] = s.neighbors.builds();
  j["threads"] = omp_get_max_threads();
  return j;
}

template <int D>
std::string progress_text(const dynamics::System<D>& s, const char* stage, const dynamics::EquilibriumReport& r,
                          long long budget, long long used, double seconds) {
  const double fraction = budget > 0 ? static_cast<double>(used) / static_cast<double>(budget) : 0.0;
  const double left = fraction > 0 ? seconds * (1.0 - fraction) / fraction : 0.0;
  return fmt::format("{} step {} | stress error {:.2e} P | max force {:.2e} | budget {:.0f}% | at most {:.0f} s left",
                     stage, s.steps, r.stress_error, r.max_force, 100.0 * fraction, left);
}

// The result folder, emptied of a stale summary, with the resolved configuration.
void prepare_output(const io::Config& c, const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw io::InputError(fmt::format("--out {}: cannot create the folder: {}", out.string(), ec.message()));
  std::filesystem::remove(out / "summary.json", ec);  // a stale summary would claim a finished run
  io::write_file_atomically(out / "config.resolved.toml", c.resolved_toml());
}

template <int D>
int run_dimension(const io::Config& c, const std::filesystem::path& out) {
  const auto start = Clock::now();
  // Bad input (a sample that cannot be built or is inconsistent) is rejected before anything is written.
  dynamics::System<D> s = io::build_system<D>(c);
  const std::string& kind = c.text("test.kind");
  std::optional<prep::ProtocolDef> protocol;
  double pressure_before = 0.0;  // set_pressure: the pressure the sample carries
  if (kind == "compress" || kind == "set_pressure") protocol = protocol_from<D>(c, s);
  if (kind == "set_pressure") {
    dynamics::prepare(s);
    pressure_before = dynamics::axis_stress(s).mean();
    if (!(pressure_before > 0.0))
      throw io::InputError(fmt::format("test.kind = \"set_pressure\": the sample carries no pressure (mean stress {:.3g}): "
                                       "it must be a packing, e.g. one saved by test.kind = \"compress\"", pressure_before));
  }
  prepare_output(c, out);
  const double pressure = c.real("sample.pressure");
  dynamics::EquilibriumCriterion criterion;
  criterion.tolerance = c.real("test.tolerance");
  criterion.reference_pressure = pressure;

  ProgressLine progress(c.text("output.progress"));
  CurveTable<D> curve(out / "curve.csv", pressure);
  std::optional<io::VtkSeries> vtk;
  if (c.boolean("output.vtk")) vtk.emplace(out / "vtk", "snapshots");
  const long long vtk_interval = c.integer("output.vtk_interval");
  long long next_vtk = vtk_interval;
  long long last_vtk_step = -1;  // a snapshot is written once per step at most
  auto snapshot = [&](dynamics::System<D>& sys) {
    if (!vtk || sys.steps == last_vtk_step) return;
    vtk->add(sys.time, sys);
    last_vtk_step = sys.steps;
  };

  bool complete = true;
  std::string reason;
  bool has_curve = false;
  std::string state;
  s.cell.h_start = s.cell.h;

  if (kind == "measure") {
    dynamics::prepare(s);
    snapshot(s);
  } else if (kind == "compress" || kind == "set_pressure") {
    has_curve = true;
    const prep::ProtocolDef& def = *protocol;
    const auto observer = [&](dynamics::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
      curve.add(sys, analysis::measure_state(sys, criterion), std::string(stage));
      curve.flush_if_stale();
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      progress.update(progress_text(sys, std::string(stage).c_str(), r, def.compression.max_steps, sys.steps, seconds));
      if (vtk_interval > 0 && sys.steps >= next_vtk) {
        snapshot(sys);
        next_vtk += vtk_interval;
      }
    };
    dynamics::prepare(s);
    snapshot(s);
    prep::ProtocolOutcome outcome;
    if (kind == "compress") {
      outcome = prep::run_protocol<D>(s, def, observer);
      state = std::string(prep::to_string(def.state));
    } else {
      outcome = prep::change_pressure<D>(s, pressure_before, def, observer);
    }
    complete = outcome.converged;
    reason = outcome.reason;
  } else if (kind == "run") {
    has_curve = true;
    for (int k = 0; k < D; ++k) {
      s.cell.driver[k].control = geometry::AxisControl::strain_rate;
      s.cell.driver[k].strain_rate = 0.0;
    }
    dynamics::prepare(s);
    snapshot(s);
    const long long total = c.integer("test.steps");
    const long long every = c.integer("test.check_interval");
    curve.add(s, analysis::measure_state(s, criterion), "run");
    for (long long k = 1; k <= total; ++k) {
      dynamics::step(s);
      if (k % every == 0 || k == total) {
        const auto m = analysis::measure_state(s, criterion);
        curve.add(s, m, "run");
        curve.flush_if_stale();
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        progress.update(progress_text(s, "run", m.equilibrium, total, k, seconds));
      }
      if (vtk_interval > 0 && k % vtk_interval == 0) snapshot(s);
    }
    reason = "steps done";
  }
  progress.finish();

  const auto measures = analysis::measure_state(s, criterion);
  snapshot(s);
  if (has_curve) curve.flush();
  if (c.boolean("output.save_sample")) io::save_sample(out / "final.sample", s);
  if (c.boolean("output.lammps_data")) io::write_lammps_data(out / "final.data", s);
  nlohmann::json summary = summary_of(s, measures, c, pressure);
  summary["test"] = kind;
  if (!state.empty()) summary["state"] = state;
  summary["complete"] = complete;
  if (!reason.empty()) summary["reason"] = reason;
  summary["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  io::write_json_file(out / "summary.json", summary);
  return complete ? 0 : kRunIncomplete;
}

}  // namespace

int run_experiment(const io::Config& c, const std::filesystem::path& out) {
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
    throw io::InputError(fmt::format("--out {}: exists and is not a folder", out.string()));
  if (c.integer("integration.threads") > 0) omp_set_num_threads(static_cast<int>(c.integer("integration.threads")));
  return c.dim() == 2 ? run_dimension<2>(c, out) : run_dimension<3>(c, out);
}

}  // namespace staircase::experiment
