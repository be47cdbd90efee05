#include "staircase/experiment/run_static.hpp"

#include <chrono>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "staircase/analysis/state_measures.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/experiment/curve_table.hpp"
#include "staircase/experiment/limit_report.hpp"
#include "staircase/experiment/progress_line.hpp"
#include "staircase/experiment/state_columns.hpp"
#include "staircase/experiment/static_config.hpp"
#include "staircase/experiment/test_kind.hpp"
#include "staircase/limit/kinematic_limit_analysis.hpp"
#include "staircase/limit/limit_analysis.hpp"
#include "staircase/sem/elastic_moduli.hpp"
#include "staircase/sem/path_following.hpp"
#include "staircase/sem/path_following_3d.hpp"

namespace staircase::experiment {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

nlohmann::json moduli_json(const sem::ElasticModuli& m) {
  nlohmann::json tensor = nlohmann::json::array();
  for (int a = 0; a < m.stiffness.rows(); ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < m.stiffness.cols(); ++b) row.push_back(m.stiffness(a, b));
    tensor.push_back(row);
  }
  return {{"bulk_modulus", m.bulk_modulus},
          {"shear_modulus", m.shear_modulus},
          {"deviatoric_shear_modulus", m.deviatoric_shear_modulus},
          {"young_modulus", m.young_modulus},
          {"poisson_ratio", m.poisson_ratio},
          {"stiffness_tensor", tensor},
          {"stiffness_tensor_notation", m.periodic ? "Voigt, engineering shear strains" : "normal components, walls"},
          {"network_grains", m.grains},
          {"network_contacts", m.contacts}};
}

template <int D>
StaticEnd run_moduli(state::System<D>& s, nlohmann::json& extra) {
  const auto t0 = Clock::now();
  StaticEnd end{true, "moduli computed"};
  try {
    const nlohmann::json moduli = moduli_json(sem::elastic_moduli<D>(s));
    for (const auto& [key, value] : moduli.items()) extra[key] = value;
  } catch (const std::runtime_error& e) {
    end = {false, e.what()};
  }
  extra["moduli_seconds"] = seconds_since(t0);
  return end;
}

template <int D>
StaticEnd run_yield(const YieldDef& yield, state::System<D>& s, const std::filesystem::path& out, nlohmann::json& extra) {
  limit::LimitDef def = yield.limit;
  const double pressure = def.pressure;
  const auto result = limit::limit_analysis<D>(s, def);
  const nlohmann::json limit = limit_summary(result, pressure);
  for (const auto& [key, value] : limit.items()) extra[key] = value;
  write_limit_forces(out / "limit_forces.csv", result);
  if (yield.kinematic_check) {
    // The dual (kinematic) LP on the same network: its optimum must equal q_u.
    const auto kinematic = limit::kinematic_limit_analysis<D>(s, result.network, def);
    const nlohmann::json check = kinematic_limit_summary(result, kinematic, pressure);
    for (const auto& [key, value] : check.items()) extra[key] = value;
    write_limit_mechanism(out / "limit_mechanism.csv", result, kinematic);
  }
  if constexpr (D == 3) {
    // The circumscribed pyramid contains the cone: with the inscribed one it brackets q_u of the cone.
    def.circumscribed = true;
    const auto upper = limit::limit_analysis<D>(s, def);
    extra["pyramid_faces"] = def.pyramid_faces;
    extra["orthogonal_cell"] = def.orthogonal_cell;
    extra["qu_over_p_upper"] =
        upper.status == limit::LimitStatus::optimal ? nlohmann::json(upper.q_u / pressure) : nlohmann::json(nullptr);
    extra["limit_seconds_upper"] = upper.seconds;
  }
  const bool optimal = result.status == limit::LimitStatus::optimal;
  return {optimal, optimal ? "limit load computed" : "limit analysis: " + result.reason};
}

// The counters and the energy ledger of a SEM path, under their summary keys (docs/formats.md).
template <int D>
void add_sem_outcome(const sem::SemOutcome& outcome, double pressure, state::System<D>& s, nlohmann::json& extra) {
  extra["q1_over_p"] = outcome.q1 / pressure;
  extra["q1_reached"] = !outcome.reached_max_q;
  extra["q1_reason"] = outcome.reason;
  extra["events"] = outcome.events;
  extra["sliding_contacts"] = outcome.sliding;
  extra["open_contacts"] = outcome.open;
  extra["factorizations"] = outcome.factorizations;
  extra["refactorizations"] = outcome.refactorizations;
  extra["reused_factorizations"] = outcome.reused_factorizations;
  extra["status_flips"] = outcome.status_flips;
  extra["status_enumerations"] = outcome.status_enumerations;
  extra["ambiguous_statuses"] = outcome.ambiguous_statuses;
  extra["status_lcp_solves"] = outcome.lcp_solves;
  extra["status_lcp_warm_solves"] = outcome.lcp_warm_solves;
  extra["weak_grains_released"] = outcome.weak_grains_released;
  if (D == 3) {
    extra["sem_probe_steps"] = outcome.probe_steps;
    extra["sem_step_retries"] = outcome.step_retries;
    extra["sem_correction_lcps"] = outcome.correction_lcps;
    extra["sem_relaxations"] = outcome.relaxations;
    extra["sem_relaxation_steps"] = outcome.relaxation_steps;
  }
  extra["low_rank_updates"] = outcome.low_rank_updates;
  extra["rebased_updates"] = outcome.rebased_updates;
  extra["sem_solves"] = outcome.solves;
  extra["sem_corrections"] = outcome.corrections;
  extra["status_iterations"] = outcome.status_iterations;
  extra["sem_factor_seconds"] = outcome.factor_seconds;
  extra["sem_solve_seconds"] = outcome.solve_seconds;
  // The ledger of the path in the DEM's places (summary "energy", reset at the start of the test).
  s.energy.boundary_work = outcome.energy.boundary_work;
  s.energy.friction_dissipation = outcome.energy.friction_dissipation;
  extra["elastic_energy"] = outcome.energy.elastic_energy;
  extra["energy_residual"] = outcome.energy.residual;
  extra["energy_released"] = outcome.energy.released;
  nlohmann::json history = nlohmann::json::array();
  for (std::size_t k = 0; k < outcome.stiffness_history.size(); ++k)
    history.push_back({{"q_over_p", outcome.q_history[k] / pressure}, {"min_eigenvalue", outcome.stiffness_history[k]}});
  extra["min_eigenvalue_history"] = history;
}

template <int D>
StaticEnd run_sem(const sem::SemDef& def, const ExperimentDef& experiment, state::System<D>& s, ProgressLine& progress,
                  const std::filesystem::path& out, nlohmann::json& extra) {
  const dynamics::EquilibriumCriterion& criterion = experiment.criterion;
  const double pressure = def.pressure;
  StateColumns<D> state_columns(experiment.output.indeterminacy, false);  // theory 13
  state_columns.start(s);
  // The energy ledger of the path (theory 13.5; no viscous dissipation in statics): the DEM's names.
  std::vector<std::string> columns = {"events", "sliding_contacts", "open_contacts", "min_eigenvalue",
                                      "second_order_work", "out_of_balance", "boundary_work",
                                      "friction_dissipation", "energy_residual"};
  for (const auto& name : state_columns.names()) columns.push_back(name);
  CurveTable<D> curve(out / "curve.csv", pressure, columns);
  const auto t0 = Clock::now();
  double sem_only = 0.0;  // wall time without the measurements of the recorded states
  auto last = Clock::now();
  // The DEM's view of the path's states: a grain out of balance there (beyond test.tolerance) carries
  // a contact the network lacks, as a rattler that the network's motion pinches.
  nlohmann::json first_unbalanced = nullptr;
  auto on_record = [&](state::System<D>& sys, const sem::SemPoint& point) {
    sem_only += seconds_since(last);
    auto m = analysis::measure_state(sys, criterion);
    if (first_unbalanced.is_null() && m.equilibrium.max_force > criterion.tolerance) first_unbalanced = point.q / pressure;
    // The springs of the network, F_el(h - h_p), which the energy balance uses: the DEM's view
    // ignores the dilation h_p of associated sliding and, near q1, counts the overlaps of grains
    // that the path lets interpenetrate without a contact (theory 13.5).
    m.elastic_energy = point.energy.elastic_energy;
    std::vector<double> values = {static_cast<double>(point.events), static_cast<double>(point.sliding),
                                  static_cast<double>(point.open), point.path_stiffness, point.second_order_work,
                                  point.residual, point.energy.boundary_work, point.energy.friction_dissipation,
                                  point.energy.residual};
    for (double v : state_columns.values(sys, m)) values.push_back(v);
    curve.add(sys, m, point.unloading ? "unloading" : "loading", {}, values);
    curve.flush_if_stale();
    progress.update(fmt::format("sem | q/P {:.4f} | events {} | sliding {} | open {}", point.q / pressure,
                                point.events, point.sliding, point.open));
    last = Clock::now();
  };
  sem::SemOutcome outcome;
  if constexpr (D == 2) outcome = sem::follow_path(s, def, on_record);
  else outcome = sem::follow_path_3d(s, def, on_record);
  sem_only += seconds_since(last);
  progress.finish();
  curve.flush();
  extra["sem_seconds"] = sem_only;
  extra["sem_wall_seconds"] = seconds_since(t0);
  extra["dem_unbalanced_q_over_p"] = first_unbalanced;
  add_sem_outcome(outcome, pressure, s, extra);
  extra["sliding_rule"] = def.parts.sliding_rule == sem::SlidingRule::associated ? "associated" : "non-associated";
  return {outcome.reached_max_q || !outcome.events_spent,
          outcome.reached_max_q ? outcome.reason : "q1: " + outcome.reason};
}

}  // namespace

template <int D>
void check_static_start(const io::Config& c, TestKind kind, const state::System<D>& s) {
  if (kind == TestKind::sem && (D == 2 ? !s.cell.all_walled() : s.cell.any_walls()))
    throw core::InputError("test.kind = \"sem\" follows the biaxial path of a 2D sample with walls "
                         "(sample.dim = 2, sample.boundary = \"walls\") or the triaxial path of a 3D periodic cell "
                         "(sample.dim = 3, sample.boundary = \"periodic\")");
  if (kind == TestKind::yield && (D == 2 ? !s.cell.all_walled() : s.cell.any_walls()))
    throw core::InputError("test.kind = \"yield\" loads a 2D sample with walls (sample.boundary = \"walls\") or a 3D "
                         "periodic cell (sample.boundary = \"periodic\")");
  if (kind == TestKind::yield && D == 3 && c.integer("test.pyramid_faces") < 3)
    throw core::InputError(fmt::format("test.pyramid_faces = {}: the pyramid inscribed in the Coulomb cone needs at least 3 faces",
                                     c.integer("test.pyramid_faces")));
}

template void check_static_start<2>(const io::Config&, TestKind, const state::System<2>&);
template void check_static_start<3>(const io::Config&, TestKind, const state::System<3>&);

template <int D>
StaticEnd run_static_test(const ExperimentDef& experiment, const io::Config& c, state::System<D>& s, ProgressLine& progress,
                          const std::filesystem::path& out, nlohmann::json& extra) {
  switch (experiment.kind) {
    case TestKind::moduli: return run_moduli<D>(s, extra);
    case TestKind::yield: return run_yield<D>(yield_definition(c, experiment.pressure), s, out, extra);
    case TestKind::sem:
      return run_sem<D>(sem_definition(c, experiment.pressure, experiment.unload_at), experiment, s, progress, out, extra);
    default: break;
  }
  throw std::logic_error(
      fmt::format("run_static_test: test.kind = \"{}\" is not a static test in {}D", to_string(experiment.kind), D));
}

template StaticEnd run_static_test<2>(const ExperimentDef&, const io::Config&, state::System<2>&, ProgressLine&,
                                      const std::filesystem::path&, nlohmann::json&);
template StaticEnd run_static_test<3>(const ExperimentDef&, const io::Config&, state::System<3>&, ProgressLine&,
                                      const std::filesystem::path&, nlohmann::json&);

}  // namespace staircase::experiment
