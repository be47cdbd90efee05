#pragma once
// Elastic moduli of a packing from the stiffness matrix of its contact network (theory 10.4): every
// contact sticking (frictionless ones keep only their normal spring), geometric and load terms
// dropped, rattlers removed. With the boundary DOFs e (strains of a periodic cell, or the
// displacements of the walls) and the grain DOFs u, static condensation gives the stiffness the
// boundary sees, V C = K_ee - K_eu K_uu^-1 K_ue. Voigt notation, engineering shear strains.
//
// Moduli reported (d = 2 and 3, a = the axial axis, the last one):
//   bulk     B = sum_{k,l <= d} C_kl / d^2 (the response to an isotropic strain);
//   shear    G = the mean of the shear diagonal C_66... (periodic), and G_dev = (C_kk - C_kl)/2 averaged
//            over the normal components (both cells);
//   Young    E = 1 / (C^-1)_aa: the initial slope of q against eps_a with the other stresses held
//            (the triaxial or biaxial test), and its Poisson ratio nu = -(C^-1)_la / (C^-1)_aa.
#include <Eigen/Dense>

#include "staircase/state/system.hpp"

namespace staircase::sem {

struct ElasticModuli {
  Eigen::MatrixXd stiffness;      // C: d x d (walls: normal components) or d(d+1)/2 square (periodic)
  bool periodic = false;
  double bulk_modulus = 0.0;
  double shear_modulus = 0.0;           // periodic: mean shear diagonal; walls: G_dev
  double deviatoric_shear_modulus = 0.0;  // G_dev
  double young_modulus = 0.0;
  double poisson_ratio = 0.0;
  std::size_t contacts = 0;       // contacts of the network
  std::size_t grains = 0;         // grains of the network (rattlers removed)
  int dofs = 0;
};

// From the state's last force evaluation (contacts carrying force). Throws std::runtime_error when
// the network has floppy modes (K_uu singular), naming how many grains it holds.
template <int D>
ElasticModuli elastic_moduli(const state::System<D>& system);

}  // namespace staircase::sem
