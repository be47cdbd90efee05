// Periodic images (theory 6): a pair that touches across a face, an edge or a corner of the cell is
// found by the neighbour list with the image of j nearest to i, l = x_j - x_i + H image, and feels
// exactly the force of the same pair placed inside the cell with the same branch vector: same normal
// and tangential forces, torques, damping (relative velocity including the affine term L l of a
// deforming cell) over several steps.
#include <gtest/gtest.h>

#include <string>

#include "staircase/dynamics/integrator.hpp"

using namespace staircase;

namespace {

template <int D>
struct PairState {
  Vec<D> force_i, force_j;
  RotVec<D> torque_i, torque_j;
  Vec<D> image;
  double normal_force;
  std::size_t touching;
};

template <int D>
PairState<D> run_pair(const Mat<D>& h, const Mat<D>& h_dot, const Vec<D>& xi, const Vec<D>& xj, int steps) {
  state::System<D> s;
  s.cell.h = h;
  s.cell.h_start = h;
  s.cell.h_dot = h_dot;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  s.particles.add(xi, 0.5, 1.0);
  s.particles.add(xj, 0.45, 1.0);
  Vec<D> vi = Vec<D>::LinSpaced(0.1, -0.2), vj = Vec<D>::LinSpaced(-0.15, 0.05);
  s.particles.set_velocity(0, vi);
  s.particles.set_velocity(1, vj);
  RotVec<D> wi = RotVec<D>::Constant(0.7), wj = RotVec<D>::Constant(-0.4);
  s.particles.set_spin(0, wi);
  s.particles.set_spin(1, wj);
  s.contact.elastic = contact::LinearSpring{1e3, 500.0};
  s.contact.friction_coefficient = 0.3;
  s.contact.damping_ratio = 0.2;
  s.neighbors.skin = 0.1;
  s.time_step = 1e-4;
  // Keep the cell as given: the velocity gradient stays Hdot H^-1 with no driver changing it.
  for (int a = 0; a < D; ++a) s.cell.driver[a].strain_rate = -h_dot(a, a) / h(a, a);
  dynamics::prepare(s);
  for (int k = 0; k < steps; ++k) dynamics::step(s);
  PairState<D> out;
  out.force_i = s.particles.force(0);
  out.force_j = s.particles.force(1);
  out.torque_i = s.particles.net_torque(0);
  out.torque_j = s.particles.net_torque(1);
  out.touching = 0;
  out.image = Vec<D>::Zero();
  out.normal_force = 0.0;
  for (std::size_t c = 0; c < s.pairs.size(); ++c)
    if (s.pairs.history.normal_force[c] > 0.0) {
      ++out.touching;
      out.image = s.pairs.image_vector(c);
      out.normal_force = s.pairs.history.normal_force[c];
    }
  return out;
}

// Places i at xi and j at xi + branch - H image (inside the cell), so that the branch vector of the
// pair is l = x_j - x_i + H image = branch; compares with the pair at the centre of the cell.
template <int D>
void check_across(const Mat<D>& h, const Vec<D>& xi, const Vec<D>& branch, const Vec<D>& image,
                  const std::string& label) {
  const Mat<D> h_dot = 1e-3 * h;  // a slowly deforming cell: the affine term L l enters v_n
  const Vec<D> xj = xi + branch - h * image;
  const Vec<D> inside_i = h * Vec<D>::Constant(0.5);
  const Vec<D> inside_j = inside_i + branch;
  for (int steps : {0, 20}) {
    const PairState<D> across = run_pair<D>(h, h_dot, xi, xj, steps);
    const PairState<D> inside = run_pair<D>(h, h_dot, inside_i, inside_j, steps);
    ASSERT_EQ(across.touching, 1u) << label;
    ASSERT_EQ(inside.touching, 1u) << label;
    EXPECT_EQ(across.image, image) << label;
    EXPECT_EQ(inside.image, Vec<D>::Zero()) << label;
    const double scale = inside.force_j.norm();
    EXPECT_GT(scale, 0.0);
    EXPECT_LT((across.force_j - inside.force_j).norm(), 1e-9 * scale) << label << ", after " << steps << " steps";
    EXPECT_LT((across.force_i - inside.force_i).norm(), 1e-9 * scale) << label;
    EXPECT_LT((across.torque_i - inside.torque_i).norm(), 1e-9 * scale) << label;
    EXPECT_LT((across.torque_j - inside.torque_j).norm(), 1e-9 * scale) << label;
    EXPECT_NEAR(across.normal_force, inside.normal_force, 1e-9 * scale) << label;
  }
}

}  // namespace

TEST(PeriodicImage, PairAcrossEachFaceAndCornerIn2D) {
  const double l = 6.0;
  const Mat<2> h = Mat<2>::Identity() * l;
  // j sits near the far face; its image nearest to i is one cell back: image -1 on that axis.
  check_across<2>(h, Vec<2>(0.2, 3.0), Vec<2>(-0.85, 0.1), Vec<2>(-1, 0), "2D, face x");
  check_across<2>(h, Vec<2>(3.0, 0.1), Vec<2>(0.2, -0.8), Vec<2>(0, -1), "2D, face y");
  check_across<2>(h, Vec<2>(0.2, 0.15), Vec<2>(-0.6, -0.6), Vec<2>(-1, -1), "2D, corner");
  // j near the low face with i near the high one: image +1.
  check_across<2>(h, Vec<2>(5.9, 2.0), Vec<2>(0.8, 0.3), Vec<2>(1, 0), "2D, face x, other way");
  check_across<2>(h, Vec<2>(5.8, 0.1), Vec<2>(0.6, -0.6), Vec<2>(1, -1), "2D, corner, mixed");
}

TEST(PeriodicImage, PairAcrossEachFaceEdgeAndCornerIn3D) {
  const double l = 6.0;
  const Mat<3> h = Mat<3>::Identity() * l;
  check_across<3>(h, Vec<3>(0.2, 3.0, 3.0), Vec<3>(-0.8, 0.2, 0.1), Vec<3>(-1, 0, 0), "3D, face x");
  check_across<3>(h, Vec<3>(3.0, 0.2, 3.0), Vec<3>(0.1, -0.8, 0.2), Vec<3>(0, -1, 0), "3D, face y");
  check_across<3>(h, Vec<3>(3.0, 3.0, 5.9), Vec<3>(0.2, 0.1, 0.8), Vec<3>(0, 0, 1), "3D, face z");
  check_across<3>(h, Vec<3>(0.2, 0.2, 3.0), Vec<3>(-0.6, -0.6, 0.1), Vec<3>(-1, -1, 0), "3D, edge xy");
  check_across<3>(h, Vec<3>(0.1, 5.9, 0.2), Vec<3>(-0.5, 0.5, -0.5), Vec<3>(-1, 1, -1), "3D, corner");
}

TEST(PeriodicImage, PairAcrossTheFaceOfAShearedCell) {
  // H with a tilt: the image shift H e_y has an x component, which the branch vector must include.
  Mat<2> h;
  h << 6.0, 1.8, 0.0, 6.0;
  check_across<2>(h, h * Vec<2>(0.4, 0.02), Vec<2>(0.3, -0.85), Vec<2>(0, -1), "2D sheared, face y");
  Mat<3> h3 = Mat<3>::Identity() * 6.0;
  h3(0, 2) = 1.2;
  h3(1, 2) = -0.9;
  check_across<3>(h3, h3 * Vec<3>(0.5, 0.5, 0.97), Vec<3>(0.2, 0.3, 0.8), Vec<3>(0, 0, 1), "3D sheared, face z");
}
