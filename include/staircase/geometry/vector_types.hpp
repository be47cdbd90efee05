#pragma once
// Small fixed-size vector types shared by every module, and the few operations whose form depends on
// the dimension. Rotations are carried as a vector with one component in 2D (the spin about z) and
// three in 3D, so that one templated code path serves disks and spheres.
#include <Eigen/Dense>

namespace staircase {

template <int D>
inline constexpr int kRotationDofs = (D == 2) ? 1 : 3;

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;
template <int D>
using RotVec = Eigen::Matrix<double, kRotationDofs<D>, 1>;

// Angular velocity times a lever arm: w x r. In 2D w is the scalar spin about z: w x r = w (-r_y, r_x).
template <int D>
inline Vec<D> cross(const RotVec<D>& w, const Vec<D>& r) {
  if constexpr (D == 2) {
    return Vec<D>(-w[0] * r[1], w[0] * r[0]);
  } else {
    return w.cross(r);
  }
}

// Moment of a force about a point: r x f. In 2D only the z component exists.
template <int D>
inline RotVec<D> moment(const Vec<D>& r, const Vec<D>& f) {
  if constexpr (D == 2) {
    RotVec<D> m;
    m[0] = r[0] * f[1] - r[1] * f[0];
    return m;
  } else {
    return r.cross(f);
  }
}

}  // namespace staircase
