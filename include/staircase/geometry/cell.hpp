#pragma once
// The simulation cell: a matrix H whose columns are the cell edges, and for each axis either periodic
// images or a pair of rigid walls (one fixed at x_k = 0, one mobile at x_k = H_kk moving along its
// normal). Walls and periodic boundaries share one description because their control is the same:
// each diagonal component H_kk is driven either at a prescribed strain rate or towards a target
// stress through its own equation of motion, M Hddot_kk = A_k (sigma_kk - sigma_target) - c Hdot_kk,
// where A_k = V / H_kk is the area (length in 2D) of the face normal to k and sigma_kk the stress
// measured on the wall (walled axis) or in the whole cell (Love-Weber, periodic axis).
//
// Compression is positive: sigma_kk > 0 pushes the walls outward, and the strain eps_k =
// (H0_kk - H_kk) / H0_kk is positive when the cell shrinks.
#include <array>
#include <stdexcept>
#include <string>

#include "staircase/geometry/vector_types.hpp"

namespace staircase::geometry {

enum class AxisBoundary { periodic, walls };
enum class AxisControl { strain_rate, stress };

struct AxisDriver {
  AxisControl control = AxisControl::strain_rate;
  double strain_rate = 0.0;    // [1/s] engineering rate of shortening, dH_kk/dt = -rate * H0_kk
  double target_stress = 0.0;  // [stress] compression positive
  double mass = 0.0;           // [mass] inertia of the wall (or of the cell component) when stress-driven
  double damping = 0.0;        // [mass/time] viscous damping of that motion
};

template <int D>
struct Cell {
  Mat<D> h = Mat<D>::Identity();
  Mat<D> h_dot = Mat<D>::Zero();
  Mat<D> h_start = Mat<D>::Identity();  // reference for strains: the state at the start of the test
  std::array<AxisBoundary, D> boundary{};
  std::array<AxisDriver, D> driver{};

  bool periodic(int k) const { return boundary[k] == AxisBoundary::periodic; }
  bool walled(int k) const { return boundary[k] == AxisBoundary::walls; }
  bool any_walls() const {
    for (int k = 0; k < D; ++k)
      if (walled(k)) return true;
    return false;
  }
  bool any_periodic() const { return !all_walled(); }
  bool all_walled() const {
    for (int k = 0; k < D; ++k)
      if (!walled(k)) return false;
    return true;
  }

  double volume() const { return h.determinant(); }
  double face_area(int k) const { return volume() / h(k, k); }

  // Mean velocity gradient of the grains, L = Hdot H^-1, restricted to the periodic axes: grains are
  // carried by a periodic cell but only pushed by walls.
  Mat<D> affine_velocity_gradient() const {
    Mat<D> l = h_dot * h.inverse();
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b)
        if (!periodic(a) || !periodic(b)) l(a, b) = 0.0;
    return l;
  }

  // Shortening strains relative to h_start (compression positive).
  Vec<D> strain() const {
    Vec<D> e;
    for (int k = 0; k < D; ++k) e[k] = (h_start(k, k) - h(k, k)) / h_start(k, k);
    return e;
  }

  // Reduced coordinates s = H^-1 x.
  Vec<D> reduced(const Vec<D>& x) const { return h.inverse() * x; }

  void validate() const {
    for (int k = 0; k < D; ++k) {
      if (!(h(k, k) > 0.0)) throw std::invalid_argument("cell: edge length along axis " + std::to_string(k) + " must be positive");
      if (any_walls())
        for (int b = 0; b < D; ++b)
          if (b != k && h(k, b) != 0.0)
            throw std::invalid_argument("cell: a cell with walls must be rectangular (H diagonal)");
    }
    if (!(volume() > 0.0)) throw std::invalid_argument("cell: H must have a positive determinant");
  }
};

}  // namespace staircase::geometry
