#pragma once
// One grain thrown at the fixed wall of a walled axis (the wall at x_k = 0, theory 3), the other axes
// periodic: the oblique-impact and tangential-spring cases of docs/validation.md 1.4, 1.5. The grain starts just above
// the wall with velocity -approach_speed along the wall axis, tangential_speed along the tangential
// axis and the given spin. The mobile wall at x_k = H_kk stays still (strain rate 0) and far away.
#include <stdexcept>

#include "staircase/state/system.hpp"

namespace staircase::scenarios {

template <int D>
struct GrainOnWallDef {
  int wall_axis = 1;               // axis whose fixed wall (x_k = 0) the grain hits
  int tangential_axis = 0;         // axis of the tangential velocity, != wall_axis
  double radius = 0.5;             // [length]
  double density = 1.0;            // [mass/length^d]
  double approach_speed = 1.0;     // v_n > 0, towards the wall [length/time]
  double tangential_speed = 0.0;   // v_t along +tangential_axis [length/time]
  RotVec<D> spin = RotVec<D>::Zero();  // initial angular velocity [1/time]
  double initial_gap = 0.0;        // [length]; 0: 1% of the radius
  double cell_size = 0.0;          // [length]; 0: 20 radii
  double skin = 0.0;               // [length]; 0: twice the initial gap
};

template <int D>
state::System<D> grain_on_wall(const GrainOnWallDef<D>& def, const contact::ContactModel& model, double time_step) {
  if (def.wall_axis == def.tangential_axis || def.wall_axis < 0 || def.wall_axis >= D || def.tangential_axis < 0 ||
      def.tangential_axis >= D)
    throw std::invalid_argument("grain_on_wall: wall_axis and tangential_axis must be distinct axes");
  const double gap = def.initial_gap > 0.0 ? def.initial_gap : 0.01 * def.radius;
  const double size = def.cell_size > 0.0 ? def.cell_size : 20.0 * def.radius;
  state::System<D> s;
  s.cell.h = Mat<D>::Identity() * size;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  s.cell.boundary[def.wall_axis] = geometry::AxisBoundary::walls;
  Vec<D> x = Vec<D>::Constant(0.5 * size);
  x[def.wall_axis] = def.radius + gap;
  s.particles.add(x, def.radius, def.density);
  Vec<D> v = Vec<D>::Zero();
  v[def.wall_axis] = -def.approach_speed;
  v[def.tangential_axis] = def.tangential_speed;
  s.particles.set_velocity(0, v);
  s.particles.set_spin(0, def.spin);
  s.contact = model;
  s.neighbors.skin = def.skin > 0.0 ? def.skin : 2.0 * gap;
  s.time_step = time_step;
  return s;
}

}  // namespace staircase::scenarios
