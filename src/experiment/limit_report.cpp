#include "staircase/experiment/limit_report.hpp"

#include <cmath>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"

namespace staircase::experiment {
namespace {

const char* status_name(limit::LimitStatus s) {
  switch (s) {
    case limit::LimitStatus::optimal: return "optimal";
    case limit::LimitStatus::unbounded: return "unbounded";
    case limit::LimitStatus::infeasible: return "infeasible";
    case limit::LimitStatus::failed: return "failed";
  }
  return "failed";
}

}  // namespace

template <int D>
nlohmann::json limit_summary(const limit::LimitResult<D>& r, double pressure) {
  std::size_t grains = 0;
  for (bool in : r.network.in_network) grains += in ? 1 : 0;
  nlohmann::json j = {{"limit_status", status_name(r.status)},
                      {"limit_reason", r.reason},
                      {"limit_sliding_contacts", r.limit_contacts},
                      {"limit_unloaded_contacts", r.unloaded_contacts},
                      {"limit_network_contacts", r.network.size()},
                      {"limit_network_grains", grains},
                      {"limit_residual", r.residual},
                      {"limit_lp_rows", r.rows},
                      {"limit_lp_columns", r.columns},
                      {"limit_seconds", r.seconds},
                      {"limit_solve_seconds", r.solve_seconds},
                      {"limit_cpu_seconds", r.cpu_seconds},
                      {"limit_solve_cpu_seconds", r.solve_cpu_seconds}};
  j["qu_over_p"] = r.status == limit::LimitStatus::optimal ? nlohmann::json(r.q_u / pressure) : nlohmann::json(nullptr);
  return j;
}

template <int D>
nlohmann::json kinematic_limit_summary(const limit::LimitResult<D>& statics, const limit::KinematicLimitResult<D>& k,
                                       double pressure) {
  const bool optimal = k.status == limit::LimitStatus::optimal;
  const double gap = limit::duality_gap(statics, k);
  nlohmann::json j = {{"limit_kinematic_status", status_name(k.status)},
                      {"limit_kinematic_reason", k.reason},
                      {"limit_kinematic_moving_contacts", k.moving_contacts},
                      {"limit_kinematic_flow_violation", k.flow_violation},
                      {"limit_kinematic_lp_rows", k.rows},
                      {"limit_kinematic_lp_columns", k.columns},
                      {"limit_kinematic_seconds", k.seconds},
                      {"limit_kinematic_solve_seconds", k.solve_seconds},
                      {"limit_kinematic_cpu_seconds", k.cpu_seconds},
                      {"limit_kinematic_solve_cpu_seconds", k.solve_cpu_seconds}};
  j["qu_over_p_kinematic"] = optimal ? nlohmann::json(k.q_u / pressure) : nlohmann::json(nullptr);
  j["qu_duality_gap"] = std::isnan(gap) ? nlohmann::json(nullptr) : nlohmann::json(gap);
  return j;
}

template <int D>
void write_limit_mechanism(const std::filesystem::path& path, const limit::LimitResult<D>& statics,
                           const limit::KinematicLimitResult<D>& k) {
  io::AtomicFileWriter file(path);
  const char* axes[] = {"x", "y", "z"};
  std::string header = "grain";
  for (int d = 0; d < D; ++d) header += fmt::format(",v_{}", axes[d]);
  if constexpr (D == 2) header += ",w";
  else header += ",w_x,w_y,w_z";
  file.write(header + "\n");
  const auto& dofs = statics.network.dofs;
  const bool have = k.status == limit::LimitStatus::optimal && k.velocity.size() == dofs.size;
  for (std::size_t g = 0; g < dofs.rotation.size(); ++g) {
    if (dofs.rotation[g] < 0) continue;  // not in the network
    std::string row = fmt::format("{}", g);
    for (int d = 0; d < D; ++d) {
      const int tr = dofs.translation[g];
      row += fmt::format(",{:.17g}", have && tr >= 0 ? k.velocity[tr + d] : 0.0);
    }
    for (int r = 0; r < kRotationDofs<D>; ++r) row += fmt::format(",{:.17g}", have ? k.velocity[dofs.rotation[g] + r] : 0.0);
    file.write(row + "\n");
  }
  file.commit();
}

template <int D>
void write_limit_forces(const std::filesystem::path& path, const limit::LimitResult<D>& r) {
  io::AtomicFileWriter file(path);
  file.write("i,j,wall,f_n,f_t,at_limit\n");
  const auto& net = r.network;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const bool wall = net.is_wall(c);
    file.write(fmt::format("{},{},{},{:.17g},{:.17g},{}\n", net.grain_i[c], wall ? -1 : static_cast<long>(net.grain_j[c]),
                           static_cast<int>(net.wall[c]), r.normal_force[c], r.tangential_force[c],
                           r.at_limit[c] ? 1 : 0));
  }
  file.commit();
}

template nlohmann::json limit_summary(const limit::LimitResult<2>&, double);
template nlohmann::json limit_summary(const limit::LimitResult<3>&, double);
template nlohmann::json kinematic_limit_summary(const limit::LimitResult<2>&, const limit::KinematicLimitResult<2>&, double);
template nlohmann::json kinematic_limit_summary(const limit::LimitResult<3>&, const limit::KinematicLimitResult<3>&, double);
template void write_limit_mechanism(const std::filesystem::path&, const limit::LimitResult<2>&,
                                    const limit::KinematicLimitResult<2>&);
template void write_limit_mechanism(const std::filesystem::path&, const limit::LimitResult<3>&,
                                    const limit::KinematicLimitResult<3>&);
template void write_limit_forces(const std::filesystem::path&, const limit::LimitResult<2>&);
template void write_limit_forces(const std::filesystem::path&, const limit::LimitResult<3>&);

}  // namespace staircase::experiment
