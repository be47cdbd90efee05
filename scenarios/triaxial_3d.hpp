#pragma once
// The curves of 3D triaxial tests as the SEM-against-DEM tests compare them: q/P, eps_1 (axial) and
// eps_v (compression positive) per row, read at a given q by linear interpolation; and the
// strain-rate-controlled DEM test on a prepared packing, the lateral stresses held at P.
#include <cmath>
#include <string>
#include <vector>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/experiment/loading_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/loading/triaxial_src.hpp"

namespace staircase::scenarios {

struct Curve {
  std::vector<double> q, eps_1, eps_v;
};

// The column e at q = x (NaN outside the curve's first rise through x).
inline double at(const Curve& c, const std::vector<double>& e, double x) {
  for (std::size_t k = 1; k < c.q.size(); ++k)
    if (c.q[k - 1] <= x && x <= c.q[k]) return e[k - 1] + (e[k] - e[k - 1]) * (x - c.q[k - 1]) / (c.q[k] - c.q[k - 1]);
  return std::nan("");
}

inline void add_row(Curve& c, const state::System<3>& s, double q) {
  const Vec<3> e = s.cell.strain();
  c.q.push_back(q);
  c.eps_1.push_back(e[2]);
  c.eps_v.push_back(e.sum());
}

// A state C packing of 100 glass beads (theory 9.4: z about 4.06, a tenth rattlers) at 100 kPa, and
// the DEM's settings for it (I = 2.5e-6: within 2 % in eps_1 of I = 1e-5 and of 1e-6).
inline const std::vector<std::string>& state_c_100() {
  static const std::vector<std::string> s = {
      "sample.dim=3",         "sample.n=100",          "sample.seed=1",           "sample.state=C",
      "sample.boundary=periodic", "sample.pressure=1e5",   "sample.low_pressure=1e4", "sample.diameter=1e-3",
      "sample.density=2500",  "contact.law=hertz_mindlin", "contact.young_modulus=7e10",
      "contact.poisson_ratio=0.3", "contact.friction=0.3", "contact.damping=0.1",   "test.tolerance=1e-4",
      "test.kind=triaxial_src", "test.inertial_number=2.5e-6", "integration.threads=1"};
  return s;
}

// The DEM on the packing: the lateral stresses held at the pressure, the axial strain at the
// settings' inertial number up to max_axial_strain, a row every record_interval. With first_loss,
// the test stops at the first fall of q by more than 1e-3 P (the rows' noise is about 1e-4 P) below
// its running maximum, which it returns there (NaN: none).
inline Curve dem_triaxial(const state::System<3>& prepared, const std::vector<std::string>& settings, double pressure,
                          double max_axial_strain, double record_interval, double* first_loss = nullptr) {
  state::System<3> dem = prepared;
  const auto config = io::Config::parse("", "test", settings);
  loading::SrcDef src;
  src.pressure = pressure;
  src.strain_rate = experiment::src_strain_rate<3>(config, dem);
  src.max_axial_strain = max_axial_strain;
  src.record_interval = record_interval;
  src.criterion.tolerance = config.real("test.tolerance");
  src.criterion.reference_pressure = pressure;
  experiment::set_boundary_inertia(dem, config.real("test.boundary_mass_factor"), config.real("test.boundary_damping_ratio"),
                                   pressure);
  Curve curve;
  double peak = -1.0, loss = std::nan("");
  loading::run_src_test<3>(dem, src, [&](state::System<3>& sys, const loading::SrcPoint& point, const dynamics::EquilibriumReport&) {
    if (point.unloading || !std::isnan(loss)) return;
    const Vec<3> stress = dynamics::axis_stress(sys);
    const double q = (stress[2] - 0.5 * (stress[0] + stress[1])) / pressure;
    add_row(curve, sys, q);
    peak = std::max(peak, q);
    if (first_loss && q < peak - 1e-3) loss = peak;
  });
  if (first_loss) *first_loss = loss;
  return curve;
}

}  // namespace staircase::scenarios
