#pragma once
// The triaxial loading path of a 3D periodic packing by the static elastoplastic method (theory
// 10.5): the lateral stresses held at P, the axial stress P + q raised (or lowered) through a
// sequence of equilibrium states of the contact network, the cell kept orthogonal (its normal
// strains are DOFs, as in the DEM's triaxial tests).
//
// Between two events the response is linear, dU = K(status)^-1 b dq, with the 3D tangent of
// theory 10.2.1. The statuses of the contacts on their Coulomb cone (slide, or stick) are the
// solution of the rate problem as a linear complementarity problem (Lemke's method); a sticking
// Hertz-Mindlin contact whose overlap fell along the previous response has its F_T rescaled with
// K_T in the tangent. A step goes to the first event (a sticking contact reaching the cone, a contact
// opening) or the next recorded level. It is taken through the force kernel of the dynamics, as one
// time step of length 1 with the grains' velocities and spins equal to their increments and the cell
// strained by the increment of its strains, so that the forces of every SEM state are those the
// DEM's contact law gives for that motion (transport and increment of F_T, return onto the cone,
// contact creation); the out-of-balance forces the finite step leaves are then removed by Newton
// corrections through the same kernel. Rattlers stay outside the network, moved with the cell.
//
// The path ends at q1 where no stable equilibrium is left: no consistent set of statuses, a singular
// consistent tangent, a negative second-order work, or an axial compliance beyond divergence_factor
// times the initial one. Only the non-associated rule: the dynamics' contact law is Coulomb's.
#include <functional>

#include "staircase/sem/path_following.hpp"

namespace staircase::sem {

using SemObserver3d = std::function<void(state::System<3>&, const SemPoint&)>;

// From an equilibrium state of a fully periodic s (forces evaluated, at rest); s is left in the
// last equilibrium state.
SemOutcome follow_path_3d(state::System<3>& s, const SemDef& def, const SemObserver3d& on_record);

}  // namespace staircase::sem
