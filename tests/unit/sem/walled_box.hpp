#pragma once
// The rectangular 2D cell of the hand-built SEM and limit-analysis tests: four walls, the lower of
// each axis fixed at 0 and the upper at the given width or height; strains measured from here. No
// grains yet, contact law and wall controls left at their defaults.
#include "staircase/dynamics/system.hpp"

namespace staircase::sem::testing {

inline dynamics::System<2> walled_box(double width, double height) {
  dynamics::System<2> s;
  s.cell.h = Mat<2>::Zero();
  s.cell.h(0, 0) = width;
  s.cell.h(1, 1) = height;
  s.cell.h_start = s.cell.h;
  s.cell.boundary.fill(geometry::AxisBoundary::walls);
  return s;
}

}  // namespace staircase::sem::testing
