#include "staircase/analysis/displacement_field.hpp"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

namespace staircase::analysis {
namespace {

// The shortest image of a difference vector on the periodic axes of the cell h.
template <int D>
Vec<D> nearest_image(const geometry::Cell<D>& cell, const Mat<D>& h_inverse, Vec<D> d) {
  Vec<D> fractional = h_inverse * d;
  bool shifted = false;
  for (int a = 0; a < D; ++a)
    if (cell.periodic(a) && std::abs(fractional[a]) > 0.5) {
      fractional[a] -= std::round(fractional[a]);
      shifted = true;
    }
  return shifted ? Vec<D>(cell.h * fractional) : d;
}

}  // namespace

template <int D>
DisplacementField<D> displacement_field(const state::System<D>& from, const state::System<D>& to) {
  const auto& p0 = from.particles;
  const auto& p1 = to.particles;
  if (p0.size() != p1.size())
    throw std::invalid_argument(fmt::format("displacements: the states have {} and {} grains", p0.size(), p1.size()));
  for (int a = 0; a < D; ++a)
    if (from.cell.boundary[a] != to.cell.boundary[a])
      throw std::invalid_argument(fmt::format("displacements: axis {} is walled in one state and periodic in the other", a));
  std::unordered_map<std::int64_t, std::size_t> index;
  for (std::size_t k = 0; k < p0.size(); ++k) index.emplace(p0.id[k], k);
  DisplacementField<D> out;
  out.deformation = to.cell.h * from.cell.h.inverse();
  const Mat<D> h_inverse = to.cell.h.inverse();
  const std::size_t n = p1.size();
  out.displacement.resize(n);
  out.non_affine.resize(n);
  Vec<D> mean = Vec<D>::Zero();
  double affine2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto found = index.find(p1.id[k]);
    if (found == index.end())
      throw std::invalid_argument(fmt::format("displacements: grain id {} of the second state is not in the first", p1.id[k]));
    const Vec<D> x0 = p0.position(found->second);
    const Vec<D> affine = (out.deformation - Mat<D>::Identity()) * x0;
    const Vec<D> fluctuation = nearest_image<D>(to.cell, h_inverse, p1.position(k) - out.deformation * x0);
    out.non_affine[k] = fluctuation;
    out.displacement[k] = affine + fluctuation;
    mean += fluctuation;
    affine2 += affine.squaredNorm();
  }
  mean /= static_cast<double>(std::max<std::size_t>(n, 1));
  for (int a = 0; a < D; ++a)
    if (!to.cell.periodic(a)) mean[a] = 0.0;
  double rms2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    out.non_affine[k] -= mean;
    out.displacement[k] -= mean;
    rms2 += out.non_affine[k].squaredNorm();
  }
  if (n) {
    out.rms_non_affine = std::sqrt(rms2 / static_cast<double>(n));
    out.rms_affine = std::sqrt(affine2 / static_cast<double>(n));
  }
  return out;
}

template <int D>
Correlation vector_correlation(const state::System<D>& s, const std::vector<Vec<D>>& u, double dr, double r_max) {
  const std::size_t n = s.particles.size();
  if (u.size() != n) throw std::invalid_argument("correlation: one vector per grain");
  if (!(dr > 0.0) || !(r_max > dr)) throw std::invalid_argument("correlation: needs 0 < dr < r_max");
  const std::size_t bins = static_cast<std::size_t>(std::ceil(r_max / dr));
  std::vector<double> sum(bins, 0.0);
  std::vector<long long> count(bins, 0);
  double mean2 = 0.0;
  for (const auto& v : u) mean2 += v.squaredNorm();
  mean2 /= static_cast<double>(std::max<std::size_t>(n, 1));
  const Mat<D> h_inverse = s.cell.h.inverse();
  std::vector<Vec<D>> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = s.particles.position(k);
#pragma omp parallel
  {
    std::vector<double> my_sum(bins, 0.0);
    std::vector<long long> my_count(bins, 0);
#pragma omp for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const double r = nearest_image<D>(s.cell, h_inverse, x[j] - x[i]).norm();
        if (r >= r_max) continue;
        const auto b = static_cast<std::size_t>(r / dr);
        my_sum[b] += u[i].dot(u[j]);
        ++my_count[b];
      }
#pragma omp critical
    for (std::size_t b = 0; b < bins; ++b) {
      sum[b] += my_sum[b];
      count[b] += my_count[b];
    }
  }
  Correlation out;
  for (std::size_t b = 0; b < bins; ++b) {
    if (count[b] == 0) continue;
    out.r.push_back((static_cast<double>(b) + 0.5) * dr);
    out.value.push_back(mean2 > 0.0 ? sum[b] / (static_cast<double>(count[b]) * mean2) : 0.0);
    out.pairs.push_back(count[b]);
  }
  // Exponential fit, ln C = -r / xi through (0, 0), over the bins up to the first one below 0.2.
  double rr = 0.0, rl = 0.0;
  for (std::size_t b = 0; b < out.r.size(); ++b) {
    if (out.value[b] <= 0.0) break;
    rr += out.r[b] * out.r[b];
    rl += -out.r[b] * std::log(out.value[b]);
    if (out.value[b] < 0.2) break;
  }
  if (rl > 0.0) out.length = rr / rl;
  double r_prev = 0.0, c_prev = 1.0;
  for (std::size_t b = 0; b < out.r.size(); ++b) {
    const double c = out.value[b];
    if (c < std::exp(-1.0)) {
      out.length_1e = r_prev + (c_prev - std::exp(-1.0)) / (c_prev - c) * (out.r[b] - r_prev);
      break;
    }
    r_prev = out.r[b];
    c_prev = c;
  }
  return out;
}

template struct DisplacementField<2>;
template struct DisplacementField<3>;
template DisplacementField<2> displacement_field(const state::System<2>&, const state::System<2>&);
template DisplacementField<3> displacement_field(const state::System<3>&, const state::System<3>&);
template Correlation vector_correlation(const state::System<2>&, const std::vector<Vec<2>>&, double, double);
template Correlation vector_correlation(const state::System<3>&, const std::vector<Vec<3>>&, double, double);

}  // namespace staircase::analysis
