#pragma once
// Displacement fields between two states of the same grains (theory 13.4): the displacement of every
// grain, its affine part from the deformation of the cell or walls, the non-affine rest, and the
// spatial correlation of the non-affine part, whose decay length measures how collective the
// rearrangements are (larger in regime II).
//
// Affine map: x -> F x with F = H_to H_from^-1 (walls: the fixed wall at 0 stays, the mobile one
// carries its grains proportionally; periodic: the homogeneous deformation of the cell). The
// non-affine displacement is u - (F - I) x_from, taken to the nearest periodic image on periodic
// axes (so it must stay below half a cell), less its mean on periodic axes (a rigid drift).
//
// Correlation: C(r) = sum_{pairs at r} u_i . u_j / (pairs(r) <|u|^2>), in bins of width dr, with
// distances in the state `to` (nearest image on periodic axes); C(0) = 1. The correlation length
// xi is fitted on C(r) = exp(-r / xi) by least squares of ln C over the bins from the first one to
// the first one below 0.2 (through the origin, where C = 1; the tail is noise); length_1e is where
// C first falls below 1/e (linear interpolation between bin centres, from C(0) = 1).
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::analysis {

template <int D>
struct DisplacementField {
  Mat<D> deformation = Mat<D>::Identity();  // F
  std::vector<Vec<D>> displacement;          // per grain of `to`, in its order [length]
  std::vector<Vec<D>> non_affine;            // [length]
  double rms_non_affine = 0.0;
  double rms_affine = 0.0;                   // of (F - I) x_from
};

// Grains are matched by id; throws std::invalid_argument when the two states are not of the same
// grains or cell kind.
template <int D>
DisplacementField<D> displacement_field(const state::System<D>& from, const state::System<D>& to);

struct Correlation {
  std::vector<double> r;        // bin centres [length]
  std::vector<double> value;    // C(r)
  std::vector<long long> pairs; // pairs in the bin
  double length = 0.0;          // xi of the exponential fit [length] (0: no positive C)
  double length_1e = 0.0;       // where C first falls below 1/e [length] (0: never)
};

// C(r) of the vectors u (one per grain of s) up to r_max, bins of width dr.
template <int D>
Correlation vector_correlation(const state::System<D>& s, const std::vector<Vec<D>>& u, double dr, double r_max);

}  // namespace staircase::analysis
