#include "staircase/experiment/limit_report.hpp"

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"

namespace staircase::experiment {
namespace {

const char* status_name(sem::LimitStatus s) {
  switch (s) {
    case sem::LimitStatus::optimal: return "optimal";
    case sem::LimitStatus::unbounded: return "unbounded";
    case sem::LimitStatus::infeasible: return "infeasible";
    case sem::LimitStatus::failed: return "failed";
  }
  return "failed";
}

}  // namespace

template <int D>
nlohmann::json limit_summary(const sem::LimitResult<D>& r, double pressure) {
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
  j["qu_over_p"] = r.status == sem::LimitStatus::optimal ? nlohmann::json(r.q_u / pressure) : nlohmann::json(nullptr);
  return j;
}

template <int D>
void write_limit_forces(const std::filesystem::path& path, const sem::LimitResult<D>& r) {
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

template nlohmann::json limit_summary(const sem::LimitResult<2>&, double);
template nlohmann::json limit_summary(const sem::LimitResult<3>&, double);
template void write_limit_forces(const std::filesystem::path&, const sem::LimitResult<2>&);
template void write_limit_forces(const std::filesystem::path&, const sem::LimitResult<3>&);

}  // namespace staircase::experiment
