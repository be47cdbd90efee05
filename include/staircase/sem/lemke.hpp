#pragma once
// Lemke's complementary pivoting method for the linear complementarity problem LCP(q, M):
//
//     find z >= 0 with w = q + M z >= 0 and w . z = 0.
//
// The method follows a path of almost-complementary basic solutions of the augmented system
// w = q + M z + d z0 (d > 0 the covering vector, z0 >= 0 an artificial variable), starting where z0
// is just large enough to make every w non-negative and pivoting until z0 leaves the basis (a
// solution) or the entering column has no positive entry (a secondary ray). Ties of the ratio test
// are broken lexicographically, so the path cannot cycle on degenerate problems.
//
// What a ray says depends on M: for a copositive-plus M (any positive semi-definite M, or any M whose
// symmetric part is) a ray proves that no solution exists; for a P-matrix (every principal minor
// positive) there is exactly one solution and Lemke finds it. In general the method may end on a ray
// although a solution exists; callers that need a decision for such M report the ray as what it is.
//
// Dense: the tableau has m rows and the m + 1 columns of the non-basic variables (those of the basic
// ones are unit vectors); each pivot costs O(m^2).
//
// Warm start. Where the caller can guess the set S of variables with z > 0 (the SEM: the contacts
// sliding before the status problem), the method starts from the complementary basis of S: z_S
// basic, solved from M_SS z_S = -q_S by a dense LU (one BLAS-3 factorization instead of the |S|
// pivots that a cold start needs to bring z_S in). If that basic solution is feasible it is the
// solution; otherwise Lemke's path starts from that basis with the covering vector d = B 1 (B the
// basis matrix), the one for which every basic variable grows with z0. That d need not be positive,
// so a ray met on that path proves nothing: it is given up for the cold start, whose rays are the
// evidence above. A guess that leaves M_SS singular is given up the same way.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace staircase::sem {

enum class LcpStatus { solved, ray, iteration_limit };

struct LcpResult {
  LcpStatus status = LcpStatus::iteration_limit;
  Eigen::VectorXd z;      // the solution (status solved)
  Eigen::VectorXd w;      // q + M z
  Eigen::VectorXd ray;    // status ray: the direction of z along the ray (z0 grows with it); along it
                          // ray . M ray = -z0' d . ray < 0 (d scaled): a direction z >= 0 of negative
                          // quadratic form, which no copositive M has
  int pivots = 0;           // pivots of the path that gave the result (0: the warm basis was feasible)
  bool warm_started = false; // the result comes from the warm basis (a path from it or its own solution)
  int abandoned_pivots = 0;  // pivots of a warm path given up for the cold start
  double residual = 0.0;  // largest of |min(w_i, z_i)| and |w - q - M z|, relative to the scale of q
};

struct LcpOptions {
  int max_pivots = 0;             // 0: 50 m + 100
  double pivot_tolerance = 1e-11; // entries below this (relative to the column's largest) are no pivot
  int threads = 0;                // threads of a pivot's row eliminations (0: OpenMP's current maximum)
  std::vector<std::uint8_t> start; // empty, or one flag per variable: the guess of those with z > 0
};

// The covering vector is d = 1 after a scaling of the rows and columns of M to unit diagonal where
// the diagonal is positive (the solution set is invariant under positive diagonal scalings).
LcpResult solve_lcp_lemke(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, const LcpOptions& options = {});

const char* to_string(LcpStatus status);

}  // namespace staircase::sem
