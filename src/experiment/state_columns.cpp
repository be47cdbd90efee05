#include "staircase/experiment/state_columns.hpp"

#include "staircase/analysis/coordination.hpp"
#include "staircase/dynamics/forces.hpp"
#include "staircase/limit/indeterminacy.hpp"

namespace staircase::experiment {
namespace {

template <int D>
double kinetic_energy(const state::System<D>& s) {
  return dynamics::grain_kinetic_energy(s) + dynamics::boundary_kinetic_energy(s);
}

}  // namespace

template <int D>
Fabric<D> contact_fabric(const state::System<D>& s, double force_tolerance) {
  const analysis::Coordination coordination = analysis::coordination(s, force_tolerance);
  const double threshold = analysis::force_threshold(s, force_tolerance);
  Fabric<D> out;
  const auto& p = s.particles;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const auto i = s.pairs.i[k], j = s.pairs.j[k];
    if (!(s.pairs.history.normal_force[k] > threshold) || coordination.rattler[i] || coordination.rattler[j]) continue;
    Vec<D> shift;
    for (int a = 0; a < D; ++a) shift[a] = s.pairs.image[a][k];
    const Vec<D> n = (p.position(j) - p.position(i) + s.cell.h * shift).normalized();
    out.tensor += n * n.transpose();
    ++out.contacts;
  }
  if (out.contacts == 0) return out;
  out.tensor /= static_cast<double>(out.contacts);
  // Moments of E(n) = (1 + a P_2): F_11 - F_lateral = a / 2 (2D), a / 5 (3D).
  double lateral = 0.0;
  for (int a = 0; a < D - 1; ++a) lateral += out.tensor(a, a) / (D - 1);
  out.anisotropy = (D == 2 ? 2.0 : 5.0) * (out.tensor(D - 1, D - 1) - lateral);
  return out;
}

template <int D>
void StateColumns<D>::start(const state::System<D>& s) {
  elastic_start_ = dynamics::elastic_energy(s);
  kinetic_start_ = kinetic_energy(s);
  has_previous_ = false;
  pairs_start_.clear();
  walls_start_.clear();
  const double threshold = analysis::force_threshold(s);
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pairs.history.normal_force[k] > threshold) pairs_start_.insert(s.pairs.key(k));
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
    if (s.wall_contacts.history.normal_force[k] > threshold) walls_start_.insert(s.wall_contacts.key(k));
}

template <int D>
std::vector<std::string> StateColumns<D>::names() const {
  std::vector<std::string> n;
  if (indeterminacy_) n = {"indeterminacy", "mechanisms"};
  if (energy_)
    for (const char* name : {"boundary_work", "friction_dissipation", "viscous_dissipation", "energy_residual"})
      n.emplace_back(name);
  for (const char* name : {"macro_second_order_work", "fabric_anisotropy", "fabric_xx", "fabric_yy"})
    n.emplace_back(name);
  if (D == 3) n.emplace_back("fabric_zz");
  n.emplace_back("contacts_opened");
  n.emplace_back("contacts_created");
  return n;
}

template <int D>
std::vector<double> StateColumns<D>::values(const state::System<D>& s, const analysis::StateMeasures<D>& m) {
  std::vector<double> v;
  if (indeterminacy_) {
    const auto h = limit::indeterminacy(s);
    v.push_back(static_cast<double>(h.degree));
    v.push_back(static_cast<double>(h.mechanisms));
  }
  const auto& e = s.energy;
  const double viscous = e.damping_dissipation + e.boundary_dissipation + e.relaxation_dissipation;
  const double residual = e.boundary_work - (dynamics::elastic_energy(s) - elastic_start_) - e.friction_dissipation -
                          viscous - (kinetic_energy(s) - kinetic_start_);
  if (energy_) v.insert(v.end(), {e.boundary_work, e.friction_dissipation, viscous, residual});
  // Axis stresses and shortening strains are both positive in compression: their product is work.
  double d2w = 0.0;
  if (has_previous_) d2w = (m.axis_stress - stress_previous_).dot(m.strain - strain_previous_);
  stress_previous_ = m.axis_stress;
  strain_previous_ = m.strain;
  has_previous_ = true;
  v.push_back(d2w);
  const Fabric<D> f = contact_fabric(s);
  v.push_back(f.anisotropy);
  for (int a = 0; a < D; ++a) v.push_back(f.tensor(a, a));
  const double threshold = analysis::force_threshold(s);
  std::size_t kept = 0, created = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pairs.history.normal_force[k] > threshold) (pairs_start_.count(s.pairs.key(k)) ? kept : created) += 1;
  for (std::size_t k = 0; k < s.wall_contacts.size(); ++k)
    if (s.wall_contacts.history.normal_force[k] > threshold)
      (walls_start_.count(s.wall_contacts.key(k)) ? kept : created) += 1;
  v.push_back(static_cast<double>(pairs_start_.size() + walls_start_.size() - kept));
  v.push_back(static_cast<double>(created));
  return v;
}

template <int D>
nlohmann::json StateColumns<D>::save() const {
  nlohmann::json j;
  j["elastic_start"] = elastic_start_;
  j["kinetic_start"] = kinetic_start_;
  j["pairs_start"] = std::vector<std::uint64_t>(pairs_start_.begin(), pairs_start_.end());
  j["walls_start"] = std::vector<std::uint64_t>(walls_start_.begin(), walls_start_.end());
  j["has_previous"] = has_previous_;
  j["stress_previous"] = std::vector<double>(stress_previous_.data(), stress_previous_.data() + D);
  j["strain_previous"] = std::vector<double>(strain_previous_.data(), strain_previous_.data() + D);
  return j;
}

template <int D>
void StateColumns<D>::restore(const nlohmann::json& j) {
  elastic_start_ = j.at("elastic_start").get<double>();
  kinetic_start_ = j.at("kinetic_start").get<double>();
  const auto pairs = j.at("pairs_start").get<std::vector<std::uint64_t>>();
  const auto walls = j.at("walls_start").get<std::vector<std::uint64_t>>();
  pairs_start_ = {pairs.begin(), pairs.end()};
  walls_start_ = {walls.begin(), walls.end()};
  has_previous_ = j.at("has_previous").get<bool>();
  const auto sp = j.at("stress_previous").get<std::vector<double>>();
  const auto ep = j.at("strain_previous").get<std::vector<double>>();
  for (int a = 0; a < D; ++a) {
    stress_previous_[a] = sp.at(a);
    strain_previous_[a] = ep.at(a);
  }
}

template <int D>
void add_indeterminacy(nlohmann::json& summary, const state::System<D>& s) {
  const auto h = limit::indeterminacy(s);
  summary["indeterminacy"] = h.degree;
  summary["mechanisms"] = h.mechanisms;
  summary["indeterminacy_seconds"] = h.seconds;  // assembly and QR
}

template void add_indeterminacy(nlohmann::json&, const state::System<2>&);
template void add_indeterminacy(nlohmann::json&, const state::System<3>&);
template struct Fabric<2>;
template struct Fabric<3>;
template Fabric<2> contact_fabric(const state::System<2>&, double);
template Fabric<3> contact_fabric(const state::System<3>&, double);
template class StateColumns<2>;
template class StateColumns<3>;

}  // namespace staircase::experiment
