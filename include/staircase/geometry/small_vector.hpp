#pragma once
// A plain aggregate of N doubles for the contact kernel. Eigen's fixed-size vectors keep their
// storage behind a pointer that stops GCC from vectorizing the pair loop across pairs (measured:
// "no vectype" on Eigen's constructor); this type is trivially copyable, its operations are loops
// over a C array, and the pair loop built on it vectorizes with gathers. Everything outside the
// kernel keeps using Eigen (Vec, Mat).
#include <cmath>
#include <type_traits>

#include "staircase/geometry/vector_types.hpp"

namespace staircase {

template <int N>
struct SmallVec {
  double c[N];

  SmallVec() = default;  // uninitialized, like a double
  template <class... T>
    requires(sizeof...(T) == N && (std::is_convertible_v<T, double> && ...))
  explicit SmallVec(T... values) : c{static_cast<double>(values)...} {}
  // From and to Eigen, for code outside the kernel (tests, wall contacts).
  template <class Derived>
  SmallVec(const Eigen::MatrixBase<Derived>& e) {  // NOLINT: implicit on purpose
    for (int k = 0; k < N; ++k) c[k] = e[k];
  }
  operator Eigen::Matrix<double, N, 1>() const { return eigen(); }  // NOLINT

  static SmallVec zero() {
    SmallVec v;
    for (int k = 0; k < N; ++k) v.c[k] = 0.0;
    return v;
  }
  static SmallVec unit(int axis) {
    SmallVec v = zero();
    v.c[axis] = 1.0;
    return v;
  }
  double& operator[](int k) { return c[k]; }
  double operator[](int k) const { return c[k]; }

  SmallVec& operator+=(const SmallVec& b) {
    for (int k = 0; k < N; ++k) c[k] += b.c[k];
    return *this;
  }
  SmallVec& operator-=(const SmallVec& b) {
    for (int k = 0; k < N; ++k) c[k] -= b.c[k];
    return *this;
  }
  SmallVec& operator*=(double s) {
    for (int k = 0; k < N; ++k) c[k] *= s;
    return *this;
  }
  friend SmallVec operator+(SmallVec a, const SmallVec& b) { return a += b; }
  friend SmallVec operator-(SmallVec a, const SmallVec& b) { return a -= b; }
  friend SmallVec operator-(SmallVec a) { return a *= -1.0; }
  friend SmallVec operator*(double s, SmallVec a) { return a *= s; }
  friend SmallVec operator*(SmallVec a, double s) { return a *= s; }
  friend SmallVec operator/(SmallVec a, double s) { return a *= 1.0 / s; }

  double dot(const SmallVec& b) const {
    double s = 0.0;
    for (int k = 0; k < N; ++k) s += c[k] * b.c[k];
    return s;
  }
  double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  Eigen::Matrix<double, N, 1> eigen() const {
    Eigen::Matrix<double, N, 1> e;
    for (int k = 0; k < N; ++k) e[k] = c[k];
    return e;
  }
};

template <int D>
using KVec = SmallVec<D>;
template <int D>
using KRot = SmallVec<kRotationDofs<D>>;

// w x r, with w the scalar spin about z in 2D.
template <int D>
inline KVec<D> cross(const KRot<D>& w, const KVec<D>& r) {
  if constexpr (D == 2) {
    return KVec<D>(-w[0] * r[1], w[0] * r[0]);
  } else {
    return KVec<D>(w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]);
  }
}

// r x f (the z component only in 2D).
template <int D>
inline KRot<D> moment(const KVec<D>& r, const KVec<D>& f) {
  if constexpr (D == 2) {
    return KRot<D>(r[0] * f[1] - r[1] * f[0]);
  } else {
    return KRot<D>(r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]);
  }
}

// A small dense matrix copied out of Eigen for use inside the kernel: y = M x.
template <int D>
struct SmallMat {
  double m[D][D];
  static SmallMat from(const Mat<D>& e) {
    SmallMat s;
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) s.m[a][b] = e(a, b);
    return s;
  }
  KVec<D> operator*(const KVec<D>& x) const {
    KVec<D> y;
    for (int a = 0; a < D; ++a) {
      y.c[a] = 0.0;
      for (int b = 0; b < D; ++b) y.c[a] += m[a][b] * x.c[b];
    }
    return y;
  }
};

}  // namespace staircase
