#include "staircase/experiment/curve_table.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"

namespace staircase::experiment {

template <int D>
CurveTable<D>::CurveTable(std::filesystem::path path, double reference_pressure, std::vector<std::string> extra_columns)
    : path_(std::move(path)),
      pressure_(reference_pressure),
      extra_columns_(extra_columns.size()),
      last_write_(std::chrono::steady_clock::now()) {
  text_ = "time,steps,eps_1,eps_2,";
  if (D == 3) text_ += "eps_3,";
  text_ += "eps_v,q_over_p,p_over_P,phi,z,z_star,rattler_fraction,sliding_fraction,kinetic_energy,"
           "elastic_energy,max_force,max_torque,in_equilibrium,sigma_xx,sigma_yy,";
  if (D == 3) text_ += "sigma_zz,";
  text_ += "peak_kinetic_energy,relaxation_steps,";
  for (const auto& name : extra_columns) text_ += name + ",";
  text_ += "stage\n";
}

template <int D>
void CurveTable<D>::add(const state::System<D>& s, const analysis::StateMeasures<D>& m, const std::string& stage,
                        const RowHistory& history, const std::vector<double>& extra) {
  if (extra.size() != extra_columns_)
    throw std::invalid_argument("curve table: a row must give a value for every extra column");
  // Axis 1 is the last Cartesian axis (axial); 2 and 3 the others in order.
  std::string row = fmt::format("{:.10g},{},{:.10g},", s.time, s.steps, m.strain[D - 1]);
  for (int k = 0; k < D - 1; ++k) row += fmt::format("{:.10g},", m.strain[k]);
  row += fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6g},{:.6g},{:.6g},{:.6g},{},",
                     m.volumetric_strain, m.deviator / pressure_, m.mean_stress / pressure_, m.solid_fraction,
                     m.coordination.z, m.coordination.z_star, m.coordination.rattler_fraction,
                     m.coordination.sliding_fraction, m.kinetic_energy, m.elastic_energy, m.equilibrium.max_force,
                     m.equilibrium.max_torque, m.equilibrium.satisfied ? 1 : 0);
  for (int k = 0; k < D; ++k) row += fmt::format("{:.10g},", m.axis_stress[k]);
  row += fmt::format("{:.6g},{},", history.peak_kinetic_energy, history.steps);
  for (double value : extra) row += fmt::format("{:.10g},", value);
  row += stage + "\n";
  text_ += row;
  ++rows_;
}

template <int D>
void CurveTable<D>::restore(std::string text) {
  const std::size_t header_end = text_.find('\n') + 1;
  if (text.compare(0, header_end, text_, 0, header_end) != 0 || text.empty() || text.back() != '\n')
    throw std::invalid_argument("curve table: the text to restore does not start with this table's header");
  text_ = std::move(text);
  rows_ = static_cast<std::size_t>(std::count(text_.begin(), text_.end(), '\n')) - 1;
}

template <int D>
void CurveTable<D>::flush() {
  io::write_file_atomically(path_, text_);
  last_write_ = std::chrono::steady_clock::now();
}

template <int D>
void CurveTable<D>::flush_if_stale() {
  if (std::chrono::steady_clock::now() - last_write_ > std::chrono::seconds(5)) flush();
}

template class CurveTable<2>;
template class CurveTable<3>;

}  // namespace staircase::experiment
