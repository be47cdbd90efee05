#pragma once
// The outputs of test.kind = "yield" (limit analysis, theory 12): the summary.json entries and the
// per-contact file limit_forces.csv of the LP optimum; with test.limit_check, the kinematic LP's
// entries and the collapse mechanism limit_mechanism.csv.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "staircase/limit/kinematic_limit_analysis.hpp"
#include "staircase/limit/limit_analysis.hpp"

namespace staircase::experiment {

// qu_over_p, limit_status, limit_sliding_contacts, ... (docs/formats.md, "summary.json").
template <int D>
nlohmann::json limit_summary(const limit::LimitResult<D>& result, double pressure);

// qu_over_p_kinematic, qu_duality_gap (|q_static - q_kinematic| / q_static), limit_kinematic_status,
// limit_kinematic_moving_contacts, limit_kinematic_lp_rows, _seconds, ... (docs/formats.md).
template <int D>
nlohmann::json kinematic_limit_summary(const limit::LimitResult<D>& statics, const limit::KinematicLimitResult<D>& kinematics,
                                       double pressure);

// One row per grain of the network: grain, v_x, v_y, [v_z], then w (2D) or w_x, w_y, w_z: the
// translation and angular velocities of the optimal mechanism per unit axial rate (2D: the axial
// wall moves at -1; 3D: e_dd = -1). Written atomically.
template <int D>
void write_limit_mechanism(const std::filesystem::path& path, const limit::LimitResult<D>& statics,
                           const limit::KinematicLimitResult<D>& kinematics);

// One row per contact of the network: i, j (-1 for a wall), wall (-1 for a grain pair, else 2 k for
// the fixed and 2 k + 1 for the mobile wall of axis k), f_n, f_t (2D: signed along t; 3D: |F_T|),
// at_limit (1 on the Coulomb cone or the pyramid's boundary). Written atomically.
template <int D>
void write_limit_forces(const std::filesystem::path& path, const limit::LimitResult<D>& result);

}  // namespace staircase::experiment
