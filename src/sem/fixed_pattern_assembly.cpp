#include "staircase/sem/fixed_pattern_assembly.hpp"

#include <algorithm>
#include <stdexcept>

namespace staircase::sem {

int FixedPatternAssembly::slot(int row, int col) const {
  const int* begin = k_.innerIndexPtr() + k_.outerIndexPtr()[col];
  const int* end = k_.innerIndexPtr() + k_.outerIndexPtr()[col + 1];
  const int* found = std::lower_bound(begin, end, row);
  return found != end && *found == row ? static_cast<int>(found - k_.innerIndexPtr()) : -1;
}

void FixedPatternAssembly::build(const state::System<2>& s, const ContactNetwork<2>& net, const StiffnessParts& parts,
                                 const Vec<2>& wall_stress) {
  k_ = assemble_stiffness(s, net, parts, wall_stress);
  k_.makeCompressed();
  first_slot_.assign(net.size() + 1, 0);
  slots_.clear();
  for (std::size_t c = 0; c < net.size(); ++c) {
    // The DOFs of a contact depend on the layout only: an open status gives them too.
    const ContactGeometry<2> g = contact_geometry(s, net, c);
    const ContactTerms<2> terms = contact_terms(net, c, g);
    first_slot_[c] = static_cast<int>(slots_.size());
    for (int a = 0; a < terms.count; ++a)
      for (int b = 0; b < terms.count; ++b) slots_.push_back(slot(terms.dof[a], terms.dof[b]));
  }
  first_slot_[net.size()] = static_cast<int>(slots_.size());
  load_slots_.clear();
  if (parts.load)
    for (int k = 0; k < 2; ++k) {
      if (net.dofs.wall[k] < 0) continue;
      for (int m = 0; m < 2; ++m)
        if (m != k && net.dofs.wall[m] >= 0) load_slots_.push_back(slot(net.dofs.wall[k], net.dofs.wall[m]));
    }
  diagonal_.assign(static_cast<std::size_t>(k_.rows()), -1);
  for (int d = 0; d < k_.rows(); ++d) diagonal_[d] = slot(d, d);
  ready_ = true;
}

Eigen::SparseMatrix<double>& FixedPatternAssembly::assemble(const state::System<2>& s, const ContactNetwork<2>& net,
                                                           const StiffnessParts& parts, const Vec<2>& wall_stress) {
  if (!ready_) throw std::logic_error("FixedPatternAssembly::assemble before build");
  double* value = k_.valuePtr();
  std::fill(value, value + k_.nonZeros(), 0.0);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.status[c] == ContactStatus::open) continue;  // zeros
    const ContactBlock<2> b = contact_block(s, net, c, parts, net.status[c], net.slide_sign[c]);
    const int* at = slots_.data() + first_slot_[c];
    for (int i = 0; i < b.count; ++i)
      for (int j = 0; j < b.count; ++j) value[*at++] += b.block(i, j);
  }
  std::size_t next = 0;
  if (parts.load)
    for (int k = 0; k < 2; ++k) {
      if (net.dofs.wall[k] < 0) continue;
      const double load = wall_stress[k] * s.cell.face_area(k);
      for (int m = 0; m < 2; ++m)
        if (m != k && net.dofs.wall[m] >= 0) value[load_slots_[next++]] += load / s.cell.h(m, m);
    }
  return k_;
}

bool FixedPatternAssembly::add_to_diagonal(int dof, double value) {
  if (dof < 0 || dof >= static_cast<int>(diagonal_.size()) || diagonal_[dof] < 0) return false;
  k_.valuePtr()[diagonal_[dof]] += value;
  return true;
}

}  // namespace staircase::sem
