#pragma once
// The micromechanical state variables of a loading path as curve.csv columns (theory 13), computed
// from the state of each recorded row and a reference taken at the start of the test:
//   indeterminacy, mechanisms      h and k of the current network (sem/indeterminacy.hpp), when enabled
//   boundary_work                  work of the walls / cell on the sample since the start [energy]
//   friction_dissipation           Coulomb sliding (and Mindlin rescaling) since the start [energy]
//   viscous_dissipation            contact and boundary damping, and kinetic energy a FIRE quench
//                                  removed, since the start [energy]
//   energy_residual                boundary_work - (elastic change + friction + viscous + kinetic change)
//   macro_second_order_work        dsigma : deps since the previous row, axis stresses and strains
//                                  (compression and shortening positive) [stress]
//   fabric_anisotropy              a of E(n) ~ 1 + a P_2(n . e_axial) (2D: 1 + a cos 2 theta) fitted by
//                                  moments: 2 (F_11 - F_22) in 2D, 5 (F_11 - (F_22 + F_33)/2) in 3D
//   fabric_xx, fabric_yy[, fabric_zz]  diagonal of F = <n (x) n> (force-carrying grain pairs)
//   contacts_opened, contacts_created  force-carrying contacts (pairs and walls) lost / gained since the start
// The SEM path (test.kind = "sem") has all but the four energy columns: it writes its own ledger
// (sem/energy_ledger.hpp: boundary_work, friction_dissipation, energy_residual; no viscous term).
// The reference is kept in checkpoints (save / restore) so that a resumed test counts from its start.
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

#include "staircase/analysis/state_measures.hpp"

namespace staircase::experiment {

// Contact orientation fabric F = <n (x) n> over force-carrying grain-grain contacts between
// non-rattlers, and its anisotropy about the axial axis (the last one).
template <int D>
struct Fabric {
  Mat<D> tensor = Mat<D>::Zero();
  double anisotropy = 0.0;
  std::size_t contacts = 0;
};

template <int D>
Fabric<D> contact_fabric(const state::System<D>& system, double force_tolerance = analysis::kDefaultForceTolerance);

template <int D>
class StateColumns {
 public:
  // with_energy: the columns of the energy ledger (DEM; the static path keeps no ledger).
  explicit StateColumns(bool with_indeterminacy, bool with_energy = true)
      : indeterminacy_(with_indeterminacy), energy_(with_energy) {}
  void start(const state::System<D>& system);  // the reference: the state at the start of the test
  std::vector<std::string> names() const;
  // The values of one row (in the order of names()); the previous row is remembered for dsigma : deps.
  std::vector<double> values(const state::System<D>& system, const analysis::StateMeasures<D>& measures);
  nlohmann::json save() const;
  void restore(const nlohmann::json& saved);

 private:
  bool indeterminacy_;
  bool energy_;
  double elastic_start_ = 0.0, kinetic_start_ = 0.0;
  std::unordered_set<std::uint64_t> pairs_start_, walls_start_;
  bool has_previous_ = false;
  Vec<D> stress_previous_ = Vec<D>::Zero(), strain_previous_ = Vec<D>::Zero();
};

// summary.json: "indeterminacy" and "mechanisms" of the state (h and k, theory 13.1), and
// "indeterminacy_seconds", the time they took.
template <int D>
void add_indeterminacy(nlohmann::json& summary, const state::System<D>& system);

}  // namespace staircase::experiment
