#include "staircase/sem/fixed_pattern_assembly.hpp"

#include <algorithm>
#include <stdexcept>

namespace staircase::sem {

template <int D>
int FixedPatternAssembly<D>::slot(int row, int col) const {
  const int* begin = k_.innerIndexPtr() + k_.outerIndexPtr()[col];
  const int* end = k_.innerIndexPtr() + k_.outerIndexPtr()[col + 1];
  const int* found = std::lower_bound(begin, end, row);
  return found != end && *found == row ? static_cast<int>(found - k_.innerIndexPtr()) : -1;
}

template <int D>
void FixedPatternAssembly<D>::build(const state::System<D>& s, const ContactNetwork<D>& net, const StiffnessParts& parts,
                                    const Vec<D>& wall_stress) {
  k_ = assemble_stiffness(s, net, parts, wall_stress);
  k_.makeCompressed();
  first_slot_.assign(net.size() + 1, 0);
  slots_.clear();
  for (std::size_t c = 0; c < net.size(); ++c) {
    // The DOFs of a contact depend on the layout only: an open status gives them too.
    const ContactGeometry<D> g = contact_geometry(s, net, c);
    const ContactTerms<D> terms = contact_terms(net, c, g);
    first_slot_[c] = static_cast<int>(slots_.size());
    for (int a = 0; a < terms.count; ++a)
      for (int b = 0; b < terms.count; ++b) slots_.push_back(slot(terms.dof[a], terms.dof[b]));
  }
  first_slot_[net.size()] = static_cast<int>(slots_.size());
  load_slots_.clear();
  if (parts.load) {
    for (int k = 0; k < D; ++k) {
      if (net.dofs.wall[k] < 0) continue;
      for (int m = 0; m < D; ++m)
        if (m != k && net.dofs.wall[m] >= 0) load_slots_.push_back(slot(net.dofs.wall[k], net.dofs.wall[m]));
    }
    if (net.dofs.strain >= 0)
      for (int k = 0; k < D; ++k)
        for (int m = 0; m < D; ++m) load_slots_.push_back(slot(net.dofs.strain + k, net.dofs.strain + m));
  }
  diagonal_.assign(static_cast<std::size_t>(k_.rows()), -1);
  for (int d = 0; d < k_.rows(); ++d) diagonal_[d] = slot(d, d);
  ready_ = true;
}

template <int D>
Eigen::SparseMatrix<double>& FixedPatternAssembly<D>::assemble(const state::System<D>& s, const ContactNetwork<D>& net,
                                                              const StiffnessParts& parts, const Vec<D>& wall_stress) {
  if (!ready_) throw std::logic_error("FixedPatternAssembly::assemble before build");
  double* value = k_.valuePtr();
  std::fill(value, value + k_.nonZeros(), 0.0);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.status[c] == ContactStatus::open) continue;  // zeros
    const ContactBlock<D> b = contact_block(s, net, c, parts, net.status[c], net.slide_sign[c]);
    const int* at = slots_.data() + first_slot_[c];
    for (int i = 0; i < b.count; ++i)
      for (int j = 0; j < b.count; ++j) value[*at++] += b.block(i, j);
  }
  std::size_t next = 0;
  if (parts.load) {
    for (int k = 0; k < D; ++k) {
      if (net.dofs.wall[k] < 0) continue;
      const double load = wall_stress[k] * s.cell.face_area(k);
      for (int m = 0; m < D; ++m)
        if (m != k && net.dofs.wall[m] >= 0) value[load_slots_[next++]] += load / s.cell.h(m, m);
    }
    if (net.dofs.strain >= 0) {
      const double volume = s.cell.volume();
      for (int k = 0; k < D; ++k)
        for (int m = 0; m < D; ++m) value[load_slots_[next++]] += wall_stress[k] * volume;
    }
  }
  return k_;
}

template <int D>
bool FixedPatternAssembly<D>::add_to_diagonal(int dof, double value) {
  if (dof < 0 || dof >= static_cast<int>(diagonal_.size()) || diagonal_[dof] < 0) return false;
  k_.valuePtr()[diagonal_[dof]] += value;
  return true;
}

template <int D>
bool FixedPatternAssembly<D>::add_to_entry(int row, int col, double value) {
  if (row < 0 || col < 0 || row >= k_.rows() || col >= k_.cols()) return false;
  const int at = slot(row, col);
  if (at < 0) return false;
  k_.valuePtr()[at] += value;
  return true;
}

template class FixedPatternAssembly<2>;
template class FixedPatternAssembly<3>;

}  // namespace staircase::sem
