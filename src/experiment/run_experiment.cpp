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
#include "staircase/dynamics/state_guard.hpp"
#include "staircase/experiment/checkpoint.hpp"
#include "staircase/experiment/convergence_estimate.hpp"
#include "staircase/experiment/curve_table.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/loading/triaxial_src.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/analysis/bulk_measures.hpp"
#include "staircase/experiment/progress_line.hpp"
#include "staircase/analysis/stair_detection.hpp"
#include "staircase/experiment/state_summary.hpp"
#include "staircase/experiment/state_columns.hpp"
#include "staircase/experiment/unload_points.hpp"
#include "staircase/experiment/output_folder.hpp"
#include "staircase/experiment/run_static.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/io/lammps_data.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/io/system_builder.hpp"
#include "staircase/io/vtk_writer.hpp"

namespace staircase::experiment {
namespace {

using Clock = std::chrono::steady_clock;

template <int D>
std::string progress_text(const state::System<D>& s, const std::string& stage, const dynamics::EquilibriumReport& r,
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

template <int D>
int run_dimension(const io::Config& c, const std::filesystem::path& out, const Checkpoint* resume = nullptr) {
  // A resumed run counts the wall time of the sessions before its checkpoint.
  const auto start = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(resume ? resume->wall_seconds : 0.0));
  // Bad input (a sample that cannot be built or is inconsistent) is rejected before anything is written.
  state::System<D> s = io::build_system<D>(c);
  const std::string& kind = c.text("test.kind");
  std::optional<prep::ProtocolDef> protocol;
  double pressure_before = 0.0;  // set_pressure: the pressure the sample carries
  const bool loading_test = kind == "biaxial_sic" || kind == "triaxial_src";
  if (kind == "compress" || kind == "set_pressure" || (loading_test && c.text("sample.from").empty()))
    protocol = protocol_from<D>(c, s);
  const std::vector<double> unload_at = unload_points(c);
  if (kind == "biaxial_sic" && !s.cell.any_walls() && D == 2)
    throw core::InputError("test.kind = \"biaxial_sic\" in 2D needs walls (sample.boundary = \"walls\")");
  if (kind == "biaxial_sic" && c.real("test.start_q_over_p") > 0.0) {
    // The increments go on from the load the state carries: it must be the one the key says.
    dynamics::prepare(s);
    const auto stress = dynamics::axis_stress(s);
    const double p = c.real("sample.pressure"), carried = (stress[D - 1] - p) / p;
    if (!(std::abs(carried - c.real("test.start_q_over_p")) <= 1e-3))
      throw core::InputError(fmt::format("key 'test.start_q_over_p' = {} but sample.from carries q/P = {:.6g} (axial stress "
                                         "{:.6g} P): give the load it was saved under", c.real("test.start_q_over_p"),
                                         carried, stress[D - 1] / p));
  }
  if (kind == "set_pressure") {
    dynamics::prepare(s);
    pressure_before = dynamics::axis_stress(s).mean();
    if (!(pressure_before > 0.0))
      throw core::InputError(fmt::format("test.kind = \"set_pressure\": the sample carries no pressure (mean stress {:.3g}): "
                                       "it must be a packing, e.g. one saved by test.kind = \"compress\"", pressure_before));
  }
  if (kind == "triaxial_src" && c.real("test.strain_rate") > 0.0) {
    // The inertial number of a rate given directly, checked as test.inertial_number is.
    const double rate = c.real("test.strain_rate"), m = io::mean_grain_mass(s), a = io::largest_diameter(s);
    const double inertial = rate / (D == 2 ? std::sqrt(c.real("sample.pressure") / m)
                                           : std::sqrt(a * c.real("sample.pressure") / m));
    if (!(inertial <= io::kMaxTestInertialNumber))
      throw core::InputError(fmt::format("key 'test.strain_rate' = {:.3g} is an inertial number of {:.3g}, beyond the {} "
                                       "of a quasistatic test", rate, inertial, io::kMaxTestInertialNumber));
  }
  prepare_output(c, out, resume != nullptr);
  const double pressure = c.real("sample.pressure");
  dynamics::EquilibriumCriterion criterion;
  criterion.tolerance = c.real("test.tolerance");
  criterion.reference_pressure = pressure;

  ProgressLine progress(c.text("output.progress"));
  StateColumns<D> state_columns(c.boolean("output.indeterminacy"));  // theory 13: loading tests only
  CurveTable<D> curve(out / "curve.csv", pressure, loading_test ? state_columns.names() : std::vector<std::string>{});
  std::optional<io::VtkSeries> vtk;
  if (c.boolean("output.vtk")) vtk.emplace(out / "vtk", "snapshots");
  const long long vtk_interval = c.integer("output.vtk_interval");
  long long next_vtk = vtk_interval;
  long long last_vtk_step = -1;  // a snapshot is written once per step at most
  auto snapshot = [&](state::System<D>& sys) {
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

  // A state that blows up ends the run at once: its rows so far and the reason are kept, nothing
  // measured on the blown state is written.
  std::optional<dynamics::StateBlowUp> blown;
  try {
    if (kind == "measure") {
      dynamics::prepare(s);
      snapshot(s);
    } else if (kind == "compress" || kind == "set_pressure") {
      has_curve = true;
      const prep::ProtocolDef& def = *protocol;
      ConvergenceEstimate estimate;
      const auto observer = [&](state::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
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
      if (resume) {
        preparation = resume->preparation;  // done before the checkpoint, and prepared.sample saved then
      } else if (protocol) {
        // A generated gas: prepare the sample first (its stages are not rows of the test's curve).
        // Its progress shows as "preparation:STAGE" (the rows are not recorded).
        ConvergenceEstimate preparation_estimate;
        const auto show = [&](state::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
          const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
          progress.update(progress_text(sys, "preparation:" + std::string(stage), r, criterion.tolerance, 0, 0, seconds,
                                        &preparation_estimate));
        };
        const PreparationRecord prepared = prepare_for_test<D>(c, s, *protocol, out, show);
        preparation = prepared.summary;
        if (!prepared.converged) {
          complete = false;
          reason = prepared.reason;
        }
      }
      if (complete) {
        if (resume) {
          // The state of the checkpoint, its frozen contact set, its rows and snapshots.
          s = io::parse_sample<D>(resume->sample, (out / kCheckpointFileName).string());
          if (resume->frozen) s.neighbors.freeze_on(resume->frozen_pairs, resume->frozen_walls);
          io::resume(s);
          curve.restore(resume->curve);
          if (vtk) vtk.emplace(out / "vtk", "snapshots", resume->vtk_times);
          next_vtk = resume->next_vtk;
          last_vtk_step = resume->last_vtk_step;
          summary_extra["resumed_from_step"] = resume->steps;
          state_columns.restore(resume->runner.at("state_columns"));
        } else {
          // The test: strains from here, its own damping, and NCC if asked.
          s.cell.h_start = s.cell.h;
          s.contact.damping_ratio = c.real("test.damping");
          s.energy = {};
          dynamics::prepare(s);
          if (c.boolean("test.ncc")) {
            s.neighbors.freeze(s.pairs, s.wall_contacts);
            dynamics::prepare(s);  // the rebuild that drops every other candidate
          }
          state_columns.start(s);
          snapshot(s);
        }
        // Checkpoints (output.checkpoint_interval): at the first checkpoint point (end of a SIC
        // increment, SRC row) once that many steps have passed since the last one; deterministic, so
        // that a resumed run takes the same checkpoints (each rebuilds the neighbour list) as the
        // run it continues.
        const long long checkpoint_interval = c.integer("output.checkpoint_interval");
        long long last_checkpoint = resume ? resume->steps : s.steps;
        const auto maybe_checkpoint = [&](state::System<D>& sys, nlohmann::json runner) {
          if (checkpoint_interval <= 0 || sys.steps - last_checkpoint < checkpoint_interval) return;
          Checkpoint point;
          point.test = kind;
          point.config = c.resolved_toml();
          point.steps = sys.steps;
          point.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
          point.runner = std::move(runner);
          point.runner["state_columns"] = state_columns.save();
          point.frozen = sys.neighbors.frozen();
          if (point.frozen) {
            point.frozen_pairs = sys.neighbors.frozen_pairs();
            point.frozen_walls = sys.neighbors.frozen_walls();
          }
          if (vtk) point.vtk_times = vtk->times();
          point.next_vtk = next_vtk;
          point.last_vtk_step = last_vtk_step;
          point.preparation = preparation;
          point.curve = curve.text();
          sys.neighbors.rebuild(sys.particles, sys.cell, sys.pairs, sys.wall_contacts);  // as io::checkpoint
          point.sample = io::format_sample(sys);
          curve.flush();  // the rows on disk at least those of the checkpoint
          write_checkpoint(out, point);
          last_checkpoint = sys.steps;
        };
        const auto record = [&](state::System<D>& sys, const std::string& stage, const RowHistory& history,
                                double shown) {
          const auto m = analysis::measure_state(sys, criterion);
          curve.add(sys, m, stage, history, state_columns.values(sys, m));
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
          def.start_q = c.real("test.start_q_over_p") * pressure;
          def.max_axial_strain = c.real("test.sic_max_axial_strain");
          for (double u : unload_at) def.unload_at.push_back(u * pressure);
          def.unload_by = c.real("test.unload_by") * pressure;
          def.relaxation.method = c.text("test.relaxation") == "fire" ? dynamics::Relaxation::fire : dynamics::Relaxation::dynamics;
          def.relaxation.fire.max_time_step_factor = c.real("test.fire_time_step_factor");
          def.relaxation.criterion = criterion;
          def.relaxation.max_steps = c.integer("test.max_steps");
          def.relaxation.check_interval = c.integer("test.check_interval");
          loading::SicProgress sic_resume;
          if (resume) sic_resume.increment = resume->runner.at("increment").get<int>();
          const auto outcome = loading::run_sic_test<D>(
              s, def, [&](state::System<D>& sys, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
                record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.relaxation_steps},
                       point.q / pressure);
              },
              {},
              [&](state::System<D>& sys, const loading::SicProgress& at) {
                maybe_checkpoint(sys, {{"increment", at.increment}});
              },
              resume ? &sic_resume : nullptr);
          complete = outcome.complete;
          reason = outcome.reason;
          summary_extra["increments"] = outcome.increments;
          summary_extra["last_equilibrium_q_over_p"] = outcome.last_equilibrium_q / pressure;
          // Where regime I ends in the DEM: the arbiter of the SEM's q1 on the same sample.
          std::optional<analysis::UnfinishedIncrement> unfinished;
          if (outcome.stalled && !outcome.stalled_unloading)
            unfinished = analysis::UnfinishedIncrement{outcome.stalled_q / pressure, outcome.stalled_axial_strain};
          const auto stair = analysis::first_stair_of_curve(curve.text(), c.real("test.stair_ratio"), 10, unfinished);
          summary_extra["first_stair_q_over_p"] = stair.found ? nlohmann::json(stair.q) : nlohmann::json(nullptr);
          summary_extra["before_first_stair_q_over_p"] = stair.found ? nlohmann::json(stair.q_before) : nlohmann::json(nullptr);
          summary_extra["first_stair_step_ratio"] =
              stair.found ? nlohmann::json(stair.strain_step / stair.typical_step) : nlohmann::json(nullptr);
          summary_extra["first_stair_unfinished"] = stair.found ? nlohmann::json(stair.unfinished) : nlohmann::json(nullptr);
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
          loading::SrcProgress src_resume;
          if (resume) {  // the boundary inertia is the checkpoint's
            src_resume.last_recorded = parse_exact_double(resume->runner.at("last_recorded"), "runner.last_recorded");
            src_resume.next_unload = resume->runner.at("next_unload").get<std::size_t>();
            src_resume.unloading = resume->runner.at("unloading").get<bool>();
            src_resume.reverse_at = parse_exact_double(resume->runner.at("reverse_at"), "runner.reverse_at");
          } else {
            io::set_boundary_inertia(s, c.real("test.boundary_mass_factor"), c.real("test.boundary_damping_ratio"), pressure);
          }
          const auto outcome = loading::run_src_test<D>(
              s, def,
              [&](state::System<D>& sys, const loading::SrcPoint& point, const dynamics::EquilibriumReport&) {
                record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.steps},
                       point.axial_strain);
              },
              [&](state::System<D>& sys, const loading::SrcProgress& at) {
                maybe_checkpoint(sys, {{"last_recorded", exact_double(at.last_recorded)},
                                       {"next_unload", at.next_unload},
                                       {"unloading", at.unloading},
                                       {"reverse_at", exact_double(at.reverse_at)}});
              },
              resume ? &src_resume : nullptr);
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
  } catch (const dynamics::StateBlowUp& e) {
    blown = e;
  }
  progress.finish();
  if (blown) {
    if (has_curve) curve.flush();
    nlohmann::json summary = {{"test", kind}, {"complete", false}, {"reason", blown->what()},
                              {"blown_up_at_step", blown->step()}};
    summary["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
    io::write_json_file(out / "summary.json", summary);
    std::error_code ec;
    std::filesystem::remove(checkpoint_path(out), ec);  // it would blow up again
    return kRunIncomplete;
  }

  const auto measures = analysis::measure_state(s, criterion);
  snapshot(s);
  if (has_curve) curve.flush();
  if (c.boolean("output.save_sample")) io::save_sample(out / "final.sample", s);
  if (c.boolean("output.lammps_data")) io::write_lammps_data(out / "final.data", s);
  nlohmann::json summary = summary_of(s, measures, c, pressure);
  summary["test"] = kind;
  if (c.boolean("output.indeterminacy")) add_indeterminacy(summary, s);
  if (!state.empty()) summary["state"] = state;
  for (const auto& [key, value] : summary_extra.items()) summary[key] = value;
  summary["complete"] = complete;
  if (!reason.empty()) summary["reason"] = reason;
  summary["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  io::write_json_file(out / "summary.json", summary);
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(out), ec);  // the run is over: nothing to resume
  return complete ? 0 : kRunIncomplete;
}

}  // namespace

int run_experiment(const io::Config& c, const std::filesystem::path& out, const std::filesystem::path& resume_dir) {
  std::error_code ec;
  if (!resume_dir.empty() && std::filesystem::exists(resume_dir, ec) && !std::filesystem::is_directory(resume_dir, ec))
    throw core::InputError(fmt::format("--resume {}: is a file, not the folder of a run", resume_dir.string()));
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
    throw core::InputError(fmt::format("--out {}: exists and is not a folder", out.string()));
  std::optional<Checkpoint> resume;
  if (!resume_dir.empty()) {
    // Refused before anything is written: another kind of test, another folder, no checkpoint,
    // another configuration.
    const std::string& kind = c.text("test.kind");
    if (kind != "biaxial_sic" && kind != "triaxial_src")
      throw core::InputError(fmt::format("--resume: test.kind = \"{}\" keeps no checkpoints (only biaxial_sic and "
                                       "triaxial_src do)", kind));
    resume = read_checkpoint(resume_dir);
    if (!std::filesystem::equivalent(resume_dir, out, ec))
      throw core::InputError(fmt::format("--resume {} --out {}: a run is resumed in its own folder (give the same "
                                       "folder, or leave --out out)", resume_dir.string(), out.string()));
    if (resume->test != kind)
      throw core::InputError(fmt::format("--resume {}: the checkpoint is of a {} test, the experiment is {}",
                                       resume_dir.string(), resume->test, kind));
    check_same_config(*resume, c, resume_dir);
  }
  if (c.integer("integration.threads") > 0) omp_set_num_threads(static_cast<int>(c.integer("integration.threads")));
  if (const std::string& kind = c.text("test.kind"); kind == "sem" || kind == "moduli" || kind == "yield")
    return run_static_experiment(c, out);
  const Checkpoint* from = resume ? &*resume : nullptr;
  return c.dim() == 2 ? run_dimension<2>(c, out, from) : run_dimension<3>(c, out, from);
}

}  // namespace staircase::experiment
