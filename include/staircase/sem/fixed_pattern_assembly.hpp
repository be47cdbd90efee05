#pragma once
// The stiffness matrix of a network whose DOF layout holds (the 2D SEM path keeps the numbering of
// its initial network, see path_following.cpp; the 3D one builds again where the network changed):
// the sparsity pattern is built once, with the place of
// every entry of every contact's block in the matrix's values, and each later assembly writes the
// values in place. Rebuilding K from triplets sorted about 10^6 entries and allocated some 10 MB per
// factorization (at 4900 disks), and the fresh pages of those allocations cost as much again in
// page faults. The entries are summed in the order of assemble_stiffness (contacts in order, then the
// load part), so the matrix is assemble_stiffness's to the bit.
#include <vector>

#include <Eigen/SparseCore>

#include "staircase/sem/stiffness_matrix.hpp"

namespace staircase::sem {

template <int D>
class FixedPatternAssembly {
 public:
  // The pattern of the network's matrix (assemble_stiffness's: every contact, open ones included)
  // and the slots of the entries. Call again when the DOF layout changed.
  void build(const state::System<D>& system, const ContactNetwork<D>& network, const StiffnessParts& parts,
             const Vec<D>& wall_stress);
  bool ready() const { return ready_; }

  // K of the current state, the pattern of build(). The returned matrix may be changed on its
  // pattern (add_to_diagonal) until the next call.
  Eigen::SparseMatrix<double>& assemble(const state::System<D>& system, const ContactNetwork<D>& network,
                                        const StiffnessParts& parts, const Vec<D>& wall_stress);

  // K(dof, dof) += value; false when the diagonal entry is not in the pattern.
  bool add_to_diagonal(int dof, double value);
  // K(row, col) += value; false when the entry is not in the pattern.
  bool add_to_entry(int row, int col, double value);

 private:
  int slot(int row, int col) const;  // index of (row, col) in the values, -1 if not in the pattern

  bool ready_ = false;
  Eigen::SparseMatrix<double> k_;
  std::vector<int> first_slot_;  // per contact: its slots start here (count x count, row by row)
  std::vector<int> slots_;
  std::vector<int> load_slots_;  // the load part, in assemble_stiffness's order
  std::vector<int> diagonal_;    // per DOF
};

}  // namespace staircase::sem
