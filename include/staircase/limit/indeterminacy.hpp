#pragma once
// Degree of force indeterminacy h and number of mechanisms k of a contact network (theory 13.1):
//   h = N_f - rank(H),  k = N_dof - rank(H),  so that h - k = N_f - N_dof (Maxwell-Calladine).
// H is the equilibrium matrix, the transpose of the kinematic map du = sum_k c_k U_k of
// sem::contact_terms: one row per degree of freedom (grain force and moment balances, the normal
// force balance of each stress-controlled wall, and, in a periodic cell, the stress balance
// sum_c F_a l_a = V sigma_aa of each stress-controlled axis), one column per force unknown:
// d per sticking contact (normal and tangential components), 1 per sliding contact (F_T = mu F_N
// along its sliding direction: the column is n + mu t_slide), 0 per open contact.
//
// The rank is computed by SuiteSparseQR (sparse QR with Heath's rank detection) on H^T scaled so
// that every entry is O(1): moment rows divided by the grain radius, periodic stress rows by the
// mean diameter. A column of R whose remaining norm is below rank_tolerance counts as dependent.
//
// Global modes accounted for (not counted in N_dof nor in k):
//  - periodic axes: the rigid translation of the packing (one grain's translation pinned);
//  - frictionless contacts only (mu = 0 for grains and walls): the grain rotations, which no force
//    can load.
// Strain-controlled walls and cell axes are fixed: their reactions are free, so the actual force
// state of a fixed periodic cell is itself a self-stress (h >= 1 there). Rattlers (theory 8.3 rule,
// applied again to the contacts that are not open) are removed.
#include <cstddef>

#include <Eigen/SparseCore>

#include "staircase/state/system.hpp"
#include "staircase/sem/contact_network.hpp"

namespace staircase::limit {

struct IndeterminacyOptions {
  double rank_tolerance = 1e-9;    // on the scaled H (entries of order 1)
  double force_tolerance = 1e-9;   // as analysis::force_threshold: below it a contact is absent
};

struct Indeterminacy {
  long long unknowns = 0;   // N_f
  long long dofs = 0;       // N_dof (global modes removed)
  long long rank = 0;       // rank(H)
  long long degree = 0;     // h = N_f - rank
  long long mechanisms = 0; // k = N_dof - rank
  long long contacts = 0;   // contacts counted (not open, between non-rattlers)
  long long sliding = 0;    // of which sliding
  long long grains = 0;     // grains of the network (rattlers removed)
  double seconds = 0.0;     // wall time of the count (assembly and QR)
};

// H^T (unknowns x equation rows), scaled as above, with the counts it was built from.
struct EquilibriumMatrix {
  Eigen::SparseMatrix<double, Eigen::ColMajor, long> transpose;
  long long dofs = 0;      // N_dof: rows less the rotations of a frictionless network
  long long contacts = 0;
  long long sliding = 0;
  long long grains = 0;
};

template <int D>
EquilibriumMatrix equilibrium_matrix(const state::System<D>& system, const sem::ContactNetwork<D>& network);

// rank of a sparse matrix by SuiteSparseQR with the given tolerance and fill-reducing ordering
// (SPQR_ORDERING_*: 7 the default, 6 METIS).
long long sparse_rank(Eigen::SparseMatrix<double, Eigen::ColMajor, long>& matrix, double tolerance, int ordering = 7);

// The network of the current DEM state (force-carrying contacts, sliding flags of the dynamics).
template <int D>
Indeterminacy indeterminacy(const state::System<D>& system, const IndeterminacyOptions& options = {});

// A given network with its own statuses (SEM path): open contacts are left out and the grains that
// become rattlers without them removed.
template <int D>
Indeterminacy indeterminacy(const state::System<D>& system, const sem::ContactNetwork<D>& network,
                            const IndeterminacyOptions& options = {});

}  // namespace staircase::limit
