#pragma once
// Grain data as structure of arrays: the force loop streams positions, velocities and spins one
// component at a time, and the measurement passes touch only the arrays they need. Cartesian
// positions are stored; in a periodic cell they are advected by the mean flow in the drift step,
// which is equivalent to storing reduced coordinates s = H^-1 x with fluctuating velocities (see
// docs/theory.md, "Periodic cell").
//
// Conventions: SI or any consistent unit system; masses are per unit thickness in 2D (m = rho pi R^2)
// and moments of inertia are m R^2 / 2 (disk) or 2 m R^2 / 5 (sphere).
#include <array>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "staircase/geometry/vector_types.hpp"

namespace staircase::geometry {

template <int D>
struct Particles {
  static constexpr int kRot = kRotationDofs<D>;

  std::vector<std::int64_t> id;                  // stable identifier (kept through files)
  std::array<std::vector<double>, D> x;          // Cartesian position
  std::array<std::vector<double>, D> v;          // velocity (fluctuation about the mean flow if periodic)
  std::array<std::vector<double>, kRot> w;       // angular velocity
  std::vector<double> angle;                     // accumulated rotation angle about z (2D only; 0 in 3D)
  std::array<std::vector<double>, D> f;          // net force of the current step
  std::array<std::vector<double>, kRot> torque;  // net torque of the current step
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> inertia;
  std::vector<double> inv_mass;
  std::vector<double> inv_inertia;

  std::size_t size() const { return radius.size(); }

  void resize(std::size_t n) {
    id.resize(n);
    for (auto* arrays : {&x, &v, &f})
      for (auto& a : *arrays) a.assign(n, 0.0);
    for (auto* arrays : {&w, &torque})
      for (auto& a : *arrays) a.assign(n, 0.0);
    angle.assign(n, 0.0);
    radius.assign(n, 0.0);
    mass.assign(n, 0.0);
    inertia.assign(n, 0.0);
    inv_mass.assign(n, 0.0);
    inv_inertia.assign(n, 0.0);
  }

  // Appends a grain of given radius and material density; mass and inertia follow from the shape.
  std::size_t add(const Vec<D>& position, double grain_radius, double density) {
    const std::size_t k = size();
    resize_keep(k + 1);
    id[k] = static_cast<std::int64_t>(k) + 1;
    for (int d = 0; d < D; ++d) x[d][k] = position[d];
    radius[k] = grain_radius;
    set_mass(k, grain_mass(grain_radius, density));
    return k;
  }

  void set_mass(std::size_t k, double m) {
    mass[k] = m;
    inertia[k] = (D == 2 ? 0.5 : 0.4) * m * radius[k] * radius[k];
    inv_mass[k] = 1.0 / m;
    inv_inertia[k] = 1.0 / inertia[k];
  }

  static double grain_mass(double r, double density) {
    if constexpr (D == 2) return density * std::numbers::pi * r * r;
    return density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  static double grain_volume(double r) { return grain_mass(r, 1.0); }

  Vec<D> position(std::size_t k) const {
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = x[d][k];
    return p;
  }
  Vec<D> velocity(std::size_t k) const {
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = v[d][k];
    return p;
  }
  RotVec<D> spin(std::size_t k) const {
    RotVec<D> p;
    for (int d = 0; d < kRot; ++d) p[d] = w[d][k];
    return p;
  }
  Vec<D> force(std::size_t k) const {
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = f[d][k];
    return p;
  }
  RotVec<D> net_torque(std::size_t k) const {
    RotVec<D> p;
    for (int d = 0; d < kRot; ++d) p[d] = torque[d][k];
    return p;
  }
  void set_position(std::size_t k, const Vec<D>& p) {
    for (int d = 0; d < D; ++d) x[d][k] = p[d];
  }
  void set_velocity(std::size_t k, const Vec<D>& p) {
    for (int d = 0; d < D; ++d) v[d][k] = p[d];
  }
  void set_spin(std::size_t k, const RotVec<D>& p) {
    for (int d = 0; d < kRot; ++d) w[d][k] = p[d];
  }

  double largest_radius() const {
    double r = 0.0;
    for (double ri : radius) r = ri > r ? ri : r;
    return r;
  }

 private:
  void resize_keep(std::size_t n) {
    id.resize(n);
    for (auto* arrays : {&x, &v, &f})
      for (auto& a : *arrays) a.resize(n, 0.0);
    for (auto* arrays : {&w, &torque})
      for (auto& a : *arrays) a.resize(n, 0.0);
    angle.resize(n, 0.0);
    radius.resize(n, 0.0);
    mass.resize(n, 0.0);
    inertia.resize(n, 0.0);
    inv_mass.resize(n, 0.0);
    inv_inertia.resize(n, 0.0);
  }
};

}  // namespace staircase::geometry
