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

#include "staircase/analysis/bulk_measures.hpp"
#include "staircase/analysis/stair_detection.hpp"
#include "staircase/analysis/state_measures.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/dynamics/integrator.hpp"
#include "staircase/dynamics/state_guard.hpp"
#include "staircase/experiment/checkpoint.hpp"
#include "staircase/experiment/convergence_estimate.hpp"
#include "staircase/experiment/curve_table.hpp"
#include "staircase/experiment/experiment_definition.hpp"
#include "staircase/experiment/loading_config.hpp"
#include "staircase/experiment/output_folder.hpp"
#include "staircase/experiment/progress_line.hpp"
#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/run_static.hpp"
#include "staircase/experiment/state_columns.hpp"
#include "staircase/experiment/state_summary.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/experiment/test_kind.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/io/json_summary.hpp"
#include "staircase/io/lammps_data.hpp"
#include "staircase/io/sample_file.hpp"
#include "staircase/io/vtk_writer.hpp"
#include "staircase/loading/biaxial_sic.hpp"
#include "staircase/loading/triaxial_src.hpp"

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

// The input checks a test needs beyond the schema's, done before anything is written.
template <int D>
void check_start(const io::Config& c, TestKind kind, state::System<D>& s) {
  if (is_static_test(kind)) check_static_start<D>(c, kind, s);
  if (kind == TestKind::sem && !c.text("sample.from").empty()) {
    // The path holds the lateral wall at P and starts from the axial load the state carries: a
    // state whose lateral stress is not P (prepared at another pressure, or loaded with another
    // contact.kappa) would start out of balance, and its q would mean nothing.
    dynamics::prepare(s);
    const double p = c.real("sample.pressure"), lateral = dynamics::axis_stress(s)[0];
    if (!(std::abs(lateral / p - 1.0) <= 1e-3))
      throw core::InputError(fmt::format(
          "test.kind = \"sem\": sample.from carries a lateral stress of {:.6g} P, not sample.pressure P = {:.6g} (to 1e-3): "
          "was it prepared at another pressure, or is contact.kappa (or contact.normal_stiffness) another than the one it "
          "was prepared with?", lateral / p, p));
  }
  if (kind == TestKind::biaxial_sic && !s.cell.any_walls() && D == 2)
    throw core::InputError("test.kind = \"biaxial_sic\" in 2D needs walls (sample.boundary = \"walls\")");
  if (kind == TestKind::biaxial_sic && c.real("test.start_q_over_p") > 0.0) {
    // The increments go on from the load the state carries: it must be the one the key says.
    dynamics::prepare(s);
    const auto stress = dynamics::axis_stress(s);
    const double p = c.real("sample.pressure"), carried = (stress[D - 1] - p) / p;
    if (!(std::abs(carried - c.real("test.start_q_over_p")) <= 1e-3))
      throw core::InputError(fmt::format("key 'test.start_q_over_p' = {} but sample.from carries q/P = {:.6g} (axial stress "
                                         "{:.6g} P): give the load it was saved under", c.real("test.start_q_over_p"),
                                         carried, stress[D - 1] / p));
  }
  if (kind == TestKind::triaxial_src && c.real("test.strain_rate") > 0.0) {
    // The inertial number of a rate given directly, checked as test.inertial_number is.
    const double rate = c.real("test.strain_rate");
    const double inertial = inertial_number_of(s, rate, c.real("sample.pressure"));
    if (!(inertial <= io::kMaxTestInertialNumber))
      throw core::InputError(fmt::format("key 'test.strain_rate' = {:.3g} is an inertial number of {:.3g}, beyond the {} "
                                       "of a quasistatic test", rate, inertial, io::kMaxTestInertialNumber));
  }
}

// set_pressure: the pressure the packing carries, which must be one.
template <int D>
double carried_pressure(state::System<D>& s) {
  dynamics::prepare(s);
  const double pressure = dynamics::axis_stress(s).mean();
  if (!(pressure > 0.0))
    throw core::InputError(fmt::format("test.kind = \"set_pressure\": the sample carries no pressure (mean stress {:.3g}): "
                                     "it must be a packing, e.g. one saved by test.kind = \"compress\"", pressure));
  return pressure;
}

// What every dynamic test has while it runs.
template <int D>
struct RunContext {
  RunContext(const io::Config& config, const ExperimentDef& definition, const std::filesystem::path& out_dir,
             Clock::time_point started, const ProgressLine::Observer& observer)
      : c(config),
        def(definition),
        out(out_dir),
        kind(definition.kind),
        start(started),
        pressure(definition.pressure),
        criterion(definition.criterion),
        progress(definition.output.progress, observer),
        state_columns(definition.output.indeterminacy),  // theory 13: loading tests only
        curve(out_dir / "curve.csv", pressure, is_loading_test(kind) ? state_columns.names() : std::vector<std::string>{}),
        vtk_interval(definition.output.vtk_interval),
        next_vtk(vtk_interval) {
    if (definition.output.vtk) vtk.emplace(out_dir / "vtk", "snapshots");
  }

  double seconds() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

  // A snapshot is written once per step at most.
  void snapshot(state::System<D>& sys) {
    if (!vtk || sys.steps == last_vtk_step) return;
    vtk->add(sys.time, sys);
    last_vtk_step = sys.steps;
  }

  // A snapshot every output.vtk_interval steps, at the first row past each multiple.
  void snapshot_if_due(state::System<D>& sys) {
    if (vtk_interval > 0 && sys.steps >= next_vtk) {
      snapshot(sys);
      next_vtk += vtk_interval;
    }
  }

  const io::Config& c;  // for the definitions that need the state (src_definition) and the checkpoints
  const ExperimentDef& def;
  std::filesystem::path out;
  TestKind kind;
  Clock::time_point start;
  double pressure;
  dynamics::EquilibriumCriterion criterion;
  ProgressLine progress;
  StateColumns<D> state_columns;
  CurveTable<D> curve;
  std::optional<io::VtkSeries> vtk;
  long long vtk_interval;
  long long next_vtk;
  long long last_vtk_step = -1;
};

// How a test ended, and what it adds to summary.json.
struct TestEnd {
  bool complete = true;
  std::string reason;
  std::string state;  // compress: the state prepared
  nlohmann::json extra = nlohmann::json::object();
};

// compress and set_pressure: the stages of the preparation are the rows.
template <int D>
TestEnd run_preparation(RunContext<D>& run, state::System<D>& s, const prep::ProtocolDef& def, double pressure_before) {
  TestEnd end;
  ConvergenceEstimate estimate;
  const auto observer = [&](state::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
    run.curve.add(sys, analysis::measure_state(sys, run.criterion), std::string(stage));
    run.curve.flush_if_stale();
    run.progress.update(progress_text(sys, std::string(stage), r, run.criterion.tolerance, 0, 0, run.seconds(), &estimate));
    run.snapshot_if_due(sys);
  };
  dynamics::prepare(s);
  run.snapshot(s);
  prep::ProtocolOutcome outcome;
  if (run.kind == TestKind::compress) {
    outcome = prep::run_protocol<D>(s, def, observer);
    end.state = std::string(prep::to_string(def.state));
  } else {
    outcome = prep::change_pressure<D>(s, pressure_before, def, observer);
  }
  // The state as saved: friction set, boundaries at rest.
  run.curve.add(s, analysis::measure_state(s, run.criterion), "final");
  end.complete = outcome.converged;
  end.reason = outcome.reason;
  return end;
}

// The summary keys of the first stair and the first burst of a SIC curve: where regime I ends in
// the DEM, the arbiter of the SEM's q1 on the same sample. The first rearrangement is the earlier.
nlohmann::json first_stair_summary(const std::string& curve_text, const ExperimentDef& def, const loading::SicOutcome& outcome,
                                   double pressure) {
  std::optional<analysis::UnfinishedIncrement> unfinished;
  if (outcome.stalled && !outcome.stalled_unloading)
    unfinished = analysis::UnfinishedIncrement{outcome.stalled_q / pressure, outcome.stalled_axial_strain};
  const auto stair = analysis::first_stair_of_curve(curve_text, def.stair_ratio, 10, unfinished);
  const auto burst = analysis::first_burst_of_curve(curve_text, def.burst_ratio, 10);
  const auto or_null = [](bool found, auto value) { return found ? nlohmann::json(value) : nlohmann::json(nullptr); };
  nlohmann::json rearrangement = nullptr;
  if (stair.found || burst.found)
    rearrangement = !burst.found ? stair.q : !stair.found ? burst.q : std::min(stair.q, burst.q);
  return {{"first_stair_q_over_p", or_null(stair.found, stair.q)},
          {"before_first_stair_q_over_p", or_null(stair.found, stair.q_before)},
          {"first_stair_step_ratio", or_null(stair.found, stair.strain_step / stair.typical_step)},
          {"first_stair_unfinished", or_null(stair.found, stair.unfinished)},
          {"first_burst_q_over_p", or_null(burst.found, burst.q)},
          {"before_first_burst_q_over_p", or_null(burst.found, burst.q_before)},
          {"first_burst_energy_ratio", or_null(burst.found, burst.peak_energy / burst.typical_energy)},
          {"first_rearrangement_q_over_p", rearrangement}};
}

// A generated gas prepared before a test: its stages are not rows of the test's curve, its
// progress shows as "preparation:STAGE".
template <int D>
PreparationRecord prepare_with_progress(RunContext<D>& run, state::System<D>& s, const prep::ProtocolDef& def) {
  ConvergenceEstimate estimate;
  const auto show = [&](state::System<D>& sys, std::string_view stage, const dynamics::EquilibriumReport& r) {
    run.progress.update(progress_text(sys, "preparation:" + std::string(stage), r, run.criterion.tolerance, 0, 0,
                                      run.seconds(), &estimate));
  };
  return prepare_for_test<D>(run.c, s, def, run.out, show);
}

// biaxial_sic and triaxial_src: prepared first (protocol) or taken as given, or continued from a
// checkpoint; rows of the test only.
template <int D>
TestEnd run_loading(RunContext<D>& run, state::System<D>& s, const std::optional<prep::ProtocolDef>& protocol,
                    const std::vector<double>& unload_at, const Checkpoint* resume) {
  const io::Config& c = run.c;
  TestEnd end;
  nlohmann::json preparation;
  if (resume) {
    preparation = resume->preparation;  // done before the checkpoint, and prepared.sample saved then
  } else if (protocol) {
    const PreparationRecord prepared = prepare_with_progress(run, s, *protocol);
    preparation = prepared.summary;
    if (!prepared.converged) {
      end.complete = false;
      end.reason = prepared.reason;
    }
  }
  if (end.complete) {
    if (resume) {
      // The state of the checkpoint, its frozen contact set, its rows and snapshots.
      s = io::parse_sample<D>(resume->sample, (run.out / kCheckpointFileName).string());
      if (resume->frozen) s.neighbors.freeze_on(resume->frozen_pairs, resume->frozen_walls);
      io::resume(s);
      run.curve.restore(resume->curve);
      if (run.vtk) run.vtk.emplace(run.out / "vtk", "snapshots", resume->vtk_times);
      run.next_vtk = resume->next_vtk;
      run.last_vtk_step = resume->last_vtk_step;
      end.extra["resumed_from_step"] = resume->steps;
      run.state_columns.restore(resume->runner.at("state_columns"));
    } else {
      // The test: strains from here, its own damping, and NCC if asked.
      s.cell.h_start = s.cell.h;
      s.contact.damping_ratio = run.def.test_damping;
      s.energy = {};
      dynamics::prepare(s);
      if (run.def.ncc) {
        s.neighbors.freeze(s.pairs, s.wall_contacts);
        dynamics::prepare(s);  // the rebuild that drops every other candidate
      }
      run.state_columns.start(s);
      run.snapshot(s);
    }
    // Checkpoints (output.checkpoint_interval): at the first checkpoint point (end of a SIC
    // increment, SRC row) once that many steps have passed since the last one; deterministic, so
    // that a resumed run takes the same checkpoints (each rebuilds the neighbour list) as the
    // run it continues.
    const long long checkpoint_interval = run.def.output.checkpoint_interval;
    long long last_checkpoint = resume ? resume->steps : s.steps;
    const auto maybe_checkpoint = [&](state::System<D>& sys, nlohmann::json runner) {
      if (checkpoint_interval <= 0 || sys.steps - last_checkpoint < checkpoint_interval) return;
      Checkpoint point;
      point.test = std::string(to_string(run.kind));
      point.config = c.resolved_toml();
      point.steps = sys.steps;
      point.wall_seconds = run.seconds();
      point.runner = std::move(runner);
      point.runner["state_columns"] = run.state_columns.save();
      point.frozen = sys.neighbors.frozen();
      if (point.frozen) {
        point.frozen_pairs = sys.neighbors.frozen_pairs();
        point.frozen_walls = sys.neighbors.frozen_walls();
      }
      if (run.vtk) point.vtk_times = run.vtk->times();
      point.next_vtk = run.next_vtk;
      point.last_vtk_step = run.last_vtk_step;
      point.preparation = preparation;
      point.curve = run.curve.text();
      sys.neighbors.rebuild(sys.particles, sys.cell, sys.pairs, sys.wall_contacts);  // as io::checkpoint
      point.sample = io::format_sample(sys);
      run.curve.flush();  // the rows on disk at least those of the checkpoint
      write_checkpoint(run.out, point);
      last_checkpoint = sys.steps;
    };
    const auto record = [&](state::System<D>& sys, const std::string& stage, const RowHistory& history, double shown) {
      const auto m = analysis::measure_state(sys, run.criterion);
      run.curve.add(sys, m, stage, history, run.state_columns.values(sys, m));
      run.curve.flush_if_stale();
      const std::string shown_text =
          run.kind == TestKind::biaxial_sic ? fmt::format("q/P {:.4f}", shown) : fmt::format("eps_1 {:.5f}", shown);
      run.progress.update(fmt::format(
          "{} | {}", progress_text(sys, stage, m.equilibrium, run.criterion.tolerance, 0, 0, run.seconds()), shown_text));
      run.snapshot_if_due(sys);
    };
    if (run.kind == TestKind::biaxial_sic) {
      const loading::SicDef def = sic_definition(c, run.criterion, unload_at);
      loading::SicProgress sic_resume;
      if (resume) sic_resume.increment = resume->runner.at("increment").get<int>();
      else set_boundary_damping(s, run.def.sic_boundary_damping_ratio, run.pressure);  // a resumed state has its own
      const auto outcome = loading::run_sic_test<D>(
          s, def, [&](state::System<D>& sys, const loading::SicPoint& point, const dynamics::EquilibriumReport&) {
            record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.relaxation_steps},
                   point.q / run.pressure);
          },
          {},
          [&](state::System<D>& sys, const loading::SicProgress& at) { maybe_checkpoint(sys, {{"increment", at.increment}}); },
          resume ? &sic_resume : nullptr);
      end.complete = outcome.complete;
      end.reason = outcome.reason;
      end.extra["increments"] = outcome.increments;
      end.extra["last_equilibrium_q_over_p"] = outcome.last_equilibrium_q / run.pressure;
      const nlohmann::json stair = first_stair_summary(run.curve.text(), run.def, outcome, run.pressure);
      for (const auto& [key, value] : stair.items()) end.extra[key] = value;
    } else {
      const loading::SrcDef def = src_definition(c, s, run.criterion, unload_at);
      loading::SrcProgress src_resume;
      if (resume) {  // the boundary inertia is the checkpoint's
        src_resume.last_recorded = parse_exact_double(resume->runner.at("last_recorded"), "runner.last_recorded");
        src_resume.next_unload = resume->runner.at("next_unload").get<std::size_t>();
        src_resume.unloading = resume->runner.at("unloading").get<bool>();
        src_resume.reverse_at = parse_exact_double(resume->runner.at("reverse_at"), "runner.reverse_at");
      } else {
        set_boundary_inertia(s, run.def.boundary_mass_factor, run.def.boundary_damping_ratio, run.pressure);
      }
      const auto outcome = loading::run_src_test<D>(
          s, def,
          [&](state::System<D>& sys, const loading::SrcPoint& point, const dynamics::EquilibriumReport&) {
            record(sys, point.unloading ? "unloading" : "loading", {point.peak_kinetic_energy, point.steps}, point.axial_strain);
          },
          [&](state::System<D>& sys, const loading::SrcProgress& at) {
            maybe_checkpoint(sys, {{"last_recorded", exact_double(at.last_recorded)},
                                   {"next_unload", at.next_unload},
                                   {"unloading", at.unloading},
                                   {"reverse_at", exact_double(at.reverse_at)}});
          },
          resume ? &src_resume : nullptr);
      end.complete = outcome.complete;
      end.reason = outcome.reason;
      end.extra["strain_rate"] = def.strain_rate;
    }
  }
  if (!preparation.is_null()) end.extra["preparation"] = preparation;
  return end;
}

// sem, moduli and yield: prepared first (protocol) or taken as given, then the test on the state
// at rest (run_static.hpp).
template <int D>
TestEnd run_static(RunContext<D>& run, state::System<D>& s, const std::optional<prep::ProtocolDef>& protocol) {
  TestEnd end;
  if (protocol) {
    const PreparationRecord prepared = prepare_with_progress(run, s, *protocol);
    end.extra["preparation"] = prepared.summary;
    if (!prepared.converged) {
      end.complete = false;
      end.reason = prepared.reason;
    }
  }
  s.cell.h_start = s.cell.h;  // strains from the state the test starts from
  s.energy = {};
  dynamics::prepare(s);
  if (!end.complete) return end;
  const StaticEnd result = run_static_test<D>(run.def, run.c, s, run.progress, run.out, end.extra);
  end.complete = result.complete;
  end.reason = result.reason;
  return end;
}

// run: test.steps steps with the boundaries held, a row every test.check_interval.
template <int D>
TestEnd run_steps(RunContext<D>& run, state::System<D>& s) {
  TestEnd end;
  for (int k = 0; k < D; ++k) {
    s.cell.driver[k].control = geometry::AxisControl::strain_rate;
    s.cell.driver[k].strain_rate = 0.0;
  }
  dynamics::prepare(s);
  run.snapshot(s);
  const long long total = run.def.steps;
  const long long every = run.def.check_interval;
  run.curve.add(s, analysis::measure_state(s, run.criterion), "run");
  for (long long k = 1; k <= total; ++k) {
    dynamics::step(s);
    if (k % every == 0 || k == total) {
      const auto m = analysis::measure_state(s, run.criterion);
      run.curve.add(s, m, "run");
      run.curve.flush_if_stale();
      run.progress.update(progress_text(s, "run", m.equilibrium, run.criterion.tolerance, total, k, run.seconds()));
    }
    if (run.vtk_interval > 0 && k % run.vtk_interval == 0) run.snapshot(s);
  }
  end.reason = "steps done";
  return end;
}

template <int D>
int run_dimension(const io::Config& c, const std::filesystem::path& out, const Checkpoint* resume,
                  const ProgressLine::Observer& observer) {
  // A resumed run counts the wall time of the sessions before its checkpoint.
  const auto start = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(resume ? resume->wall_seconds : 0.0));
  // Bad input (a sample that cannot be built or is inconsistent) is rejected before anything is written.
  state::System<D> s = experiment::build_system<D>(c);
  std::optional<prep::ProtocolDef> protocol;
  const ExperimentDef def = experiment_definition(c);
  const TestKind kind = def.kind;
  if (is_preparation_test(kind) || ((is_loading_test(kind) || is_static_test(kind)) && def.prepare_first))
    protocol = protocol_from<D>(c, s);
  const std::vector<double>& unload_at = def.unload_at;
  check_start(c, kind, s);
  const double pressure_before = kind == TestKind::set_pressure ? carried_pressure(s) : 0.0;
  prepare_output(c, out, resume != nullptr);
  RunContext<D> run(c, def, out, start, observer);
  s.cell.h_start = s.cell.h;

  // A state that blows up ends the run at once: its rows so far and the reason are kept, nothing
  // measured on the blown state is written.
  TestEnd end;
  std::optional<dynamics::StateBlowUp> blown;
  try {
    switch (kind) {
      case TestKind::measure:
        dynamics::prepare(s);
        run.snapshot(s);
        break;
      case TestKind::compress:
      case TestKind::set_pressure: end = run_preparation(run, s, *protocol, pressure_before); break;
      case TestKind::biaxial_sic:
      case TestKind::triaxial_src: end = run_loading(run, s, protocol, unload_at, resume); break;
      case TestKind::run: end = run_steps(run, s); break;
      case TestKind::sem:
      case TestKind::moduli:
      case TestKind::yield: end = run_static(run, s, protocol); break;
    }
  } catch (const dynamics::StateBlowUp& e) {
    blown = e;
  }
  run.progress.finish();
  const std::string kind_name(to_string(kind));
  // Every dynamic test but measure writes its rows here; sem writes its own (run_static.hpp).
  const bool has_curve = kind != TestKind::measure && !is_static_test(kind);
  if (blown) {
    if (has_curve) run.curve.flush();
    nlohmann::json summary = {{"test", kind_name}, {"complete", false}, {"reason", blown->what()},
                              {"blown_up_at_step", blown->step()}};
    summary["wall_seconds"] = run.seconds();
    io::write_json_file(out / "summary.json", summary);
    std::error_code ec;
    std::filesystem::remove(checkpoint_path(out), ec);  // it would blow up again
    return kRunIncomplete;
  }

  const auto measures = analysis::measure_state(s, run.criterion);
  run.snapshot(s);
  if (has_curve) run.curve.flush();
  if (def.output.save_sample) io::save_sample(out / "final.sample", s);
  if (def.output.lammps_data) io::write_lammps_data(out / "final.data", s);
  nlohmann::json summary = summary_of(s, measures, c, run.pressure);
  summary["test"] = kind_name;
  if (def.output.indeterminacy) add_indeterminacy(summary, s);
  if (!end.state.empty()) summary["state"] = end.state;
  for (const auto& [key, value] : end.extra.items()) summary[key] = value;
  summary["complete"] = end.complete;
  if (!end.reason.empty()) summary["reason"] = end.reason;
  summary["wall_seconds"] = run.seconds();
  io::write_json_file(out / "summary.json", summary);
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(out), ec);  // the run is over: nothing to resume
  return end.complete ? 0 : kRunIncomplete;
}

}  // namespace

int run_experiment(const io::Config& c, const std::filesystem::path& out, const std::filesystem::path& resume_dir,
                   const ProgressLine::Observer& observer) {
  std::error_code ec;
  if (!resume_dir.empty() && std::filesystem::exists(resume_dir, ec) && !std::filesystem::is_directory(resume_dir, ec))
    throw core::InputError(fmt::format("--resume {}: is a file, not the folder of a run", resume_dir.string()));
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
    throw core::InputError(fmt::format("--out {}: exists and is not a folder", out.string()));
  const TestKind kind = test_kind(c);
  std::optional<Checkpoint> resume;
  if (!resume_dir.empty()) {
    // Refused before anything is written: another kind of test, another folder, no checkpoint,
    // another configuration.
    if (!is_loading_test(kind))
      throw core::InputError(fmt::format("--resume: test.kind = \"{}\" keeps no checkpoints (only biaxial_sic and "
                                       "triaxial_src do)", to_string(kind)));
    resume = read_checkpoint(resume_dir);
    if (!std::filesystem::equivalent(resume_dir, out, ec))
      throw core::InputError(fmt::format("--resume {} --out {}: a run is resumed in its own folder (give the same "
                                       "folder, or leave --out out)", resume_dir.string(), out.string()));
    if (resume->test != to_string(kind))
      throw core::InputError(fmt::format("--resume {}: the checkpoint is of a {} test, the experiment is {}",
                                       resume_dir.string(), resume->test, to_string(kind)));
    check_same_config(*resume, c, resume_dir);
  }
  if (c.integer("integration.threads") > 0) omp_set_num_threads(static_cast<int>(c.integer("integration.threads")));
  const Checkpoint* from = resume ? &*resume : nullptr;
  return c.dim() == 2 ? run_dimension<2>(c, out, from, observer) : run_dimension<3>(c, out, from, observer);
}

}  // namespace staircase::experiment
