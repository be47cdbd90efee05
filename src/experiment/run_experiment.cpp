#include "staircase/experiment/run_experiment.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>

#include <Eigen/Eigenvalues>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "staircase/analysis/state_measures.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/convergence_estimate.hpp"
#include "staircase/experiment/curve_table.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/loading/triaxial_src.hpp"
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
std::string progress_text(const dynamics::System<D>& s, const std::string& stage, const dynamics::EquilibriumReport& r,
                          double tolerance, long long budget, long long used, double seconds,
                          ConvergenceEstimate* estimate = nullptr) {
  const double fraction = budget > 0 ? static_cast<double>(used) / static_cast<double>(budget) : 0.0;
  std::string text = fmt::format("{} step {} | stress error {:.2e} P | max force {:.2e}", stage, s.steps, r.stress_error,
                                 r.max_force);
  if (estimate) {
    estimate->add(stage, s.steps, seconds, std::max({r.max_force, r.max_torque, r.stress_error}) / tolerance);
    if (const auto left = estimate->seconds_left()) text += fmt::format(" | about {:.0f} s left in this stage", *left);
  } else if (fraction > 0.0) {
    text += fmt::format(" | {:.0f}% | {:.0f} s left", 100.0 * fraction, seconds * (1.0 - fraction) / fraction);
  }
  return text;
}

// test.unload_at: comma-separated numbers, ascending.
std::vector<double> unload_points(const io::Config& c) {
  std::vector<double> points;
  const std::string& text = c.text("test.unload_at");
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::string item = text.substr(begin, end - begin);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    char* stop = nullptr;
    const double x = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(x) || x <= 0.0 || (!points.empty() && x <= points.back()))
      throw io::InputError(fmt::format("test.unload_at = \"{}\": expected positive numbers in ascending order, "
                                       "separated by commas (at \"{}\")", text, item));
    points.push_back(x);
    begin = end + 1;
  }
  if (!points.empty() && !(c.real("test.unload_by") > 0.0))
    throw io::InputError("test.unload_at is set: test.unload_by must be > 0");
  return points;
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
  const bool loading_test = kind == "biaxial_sic" || kind == "triaxial_src";
  if (kind == "compress" || kind == "set_pressure" || (loading_test && c.text("sample.from").empty()))
    protocol = protocol_from<D>(c, s);
  const std::vector<double> unload_at = unload_points(c);
  if (kind == "biaxial_sic" && !s.cell.any_walls() && D == 2)
    throw io::InputError("test.kind = \"biaxial_sic\" in 2D needs walls (sample.boundary = \"walls\")");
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
  nlohmann::json summary_extra = nlohmann::json::object();
  s.cell.h_start = s.cell.h;

  if (kind == "measure") {
    dynamics::prepare(s);
    snapshot(s);
  } else if (kind == "compress" || kind == "set_pressure") {
    has_curve = true;
    const prep::ProtocolDef& def = *protocol;
    ConvergenceEstimate estimate;
    const auto observer = [&](dynamics::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
      curve.add(sys, analysis::measure_state(sys, criterion), std::string(stage));
      curve.flush_if_stale();
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      progress.update(progress_text(sys, std::string(stage), r, criterion.tolerance, 0, 0, seconds, &estimate));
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
    // The state as saved: friction set, boundaries at rest.
    curve.add(s, analysis::measure_state(s, criterion), "final");
    complete = outcome.converged;
    reason = outcome.reason;
  } else if (loading_test) {
    has_curve = true;
    nlohmann::json preparation;
    if (protocol) {
      // A generated gas: prepare the sample first (its stages are not rows of the test's curve).
      const auto prepared = prep::run_protocol<D>(s, *protocol);
      preparation = {{"state", std::string(prep::to_string(protocol->state))}, {"converged", prepared.converged},
                     {"reason", prepared.reason}, {"steps", s.steps},
                     {"phi", analysis::solid_fraction(s)}, {"z_star", analysis::coordination(s).z_star}};
      if (!prepared.converged) {
        complete = false;
        reason = "preparation: " + prepared.reason;
      }
      if (c.boolean("output.save_sample")) io::save_sample(out / "prepared.sample", s);
    }
    if (complete) {
      // The test: strains from here, its own damping, and NCC if asked.
      s.cell.h_start = s.cell.h;
      s.contact.damping_ratio = c.real("test.damping");
      s.energy = {};
      dynamics::prepare(s);
      if (c.boolean("test.ncc")) {
        s.neighbors.freeze(s.pairs, s.wall_contacts);
        dynamics::prepare(s);  // the rebuild that drops every other candidate
      }
      snapshot(s);
      const auto record = [&](dynamics::System<D>& sys, const std::string& stage, const RowHistory& history,
                              double shown) {
        const auto m = analysis::measure_state(sys, criterion);
        curve.add(sys, m, stage, history);
        curve.flush_if_stale();
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        progress.update(fmt::format("{} | {}", progress_text(sys, stage, m.equilibrium, criterion.tolerance, 0, 0, seconds),
                                    kind == "biaxial_sic" ? fmt::format("q/P {:.4f}", shown) : fmt::format("eps_1 {:.5f}", shown)));
        if (vtk_interval > 0 && sys.steps >= next_vtk) {
          snapshot(sys);
          next_vtk += vtk_interval;
        }
      };
      if (kind == "biaxial_sic") {
        loading::SicDef def;
        def.pressure = pressure;
        def.dq = c.real("test.dq_over_p") * pressure;
        def.max_q = c.real("test.max_q_over_p") * pressure;
        for (double u : unload_at) def.unload_at.push_back(u * pressure);
        def.unload_by = c.real("test.unload_by") * pressure;
        def.relaxation.method = c.text("test.relaxation") == "fire" ? dynamics::Relaxation::fire : dynamics::Relaxation::dynamics;
        def.relaxation.fire.max_time_step_factor = c.real("test.fire_time_step_factor");
        def.relaxation.criterion = criterion;
        def.relaxation.max_steps = c.integer("test.max_steps");
        def.relaxation.check_interval = c.integer("test.check_interval");
        const auto outcome = loading::run_sic_test<D>(
            s, def, [&](dynamics::System<D>& sys, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
              record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.relaxation_steps},
                     point.q / pressure);
            });
        complete = outcome.complete;
        reason = outcome.reason;
        summary_extra["increments"] = outcome.increments;
        summary_extra["last_equilibrium_q_over_p"] = outcome.last_equilibrium_q / pressure;
      } else {
        loading::SrcDef def;
        def.pressure = pressure;
        def.strain_rate = c.real("test.strain_rate");
        if (def.strain_rate == 0.0) {
          const double m = io::mean_grain_mass(s);
          const double a = io::largest_diameter(s);
          def.strain_rate = c.real("test.inertial_number") * (D == 2 ? std::sqrt(pressure / m) : std::sqrt(a * pressure / m));
        }
        def.max_axial_strain = c.real("test.max_axial_strain");
        def.record_interval = c.real("test.record_interval");
        def.unload_at = unload_at;
        def.unload_by = c.real("test.unload_by");
        def.criterion = criterion;
        io::set_boundary_inertia(s, c.real("test.boundary_mass_factor"), c.real("test.boundary_damping_ratio"), pressure);
        const auto outcome = loading::run_src_test<D>(
            s, def, [&](dynamics::System<D>& sys, const loading::SrcPoint& point, const dynamics::EquilibriumReport&) {
              record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.steps},
                     point.axial_strain);
            });
        complete = outcome.complete;
        reason = outcome.reason;
        summary_extra["strain_rate"] = def.strain_rate;
      }
    }
    if (!preparation.is_null()) summary_extra["preparation"] = preparation;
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
        progress.update(progress_text(s, "run", m.equilibrium, criterion.tolerance, total, k, seconds));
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
  for (const auto& [key, value] : summary_extra.items()) summary[key] = value;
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
