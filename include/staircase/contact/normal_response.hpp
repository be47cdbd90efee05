#pragma once
// What a contact law returns for a given overlap: the elastic normal force and the two tangent
// stiffnesses. The same numbers feed the time integrator (forces) and the static solver (stiffness
// matrix), so a law is written once for both.

namespace staircase::contact {

struct NormalResponse {
  double elastic_force;         // F_N without damping [force]
  double normal_stiffness;      // K_N = dF_N/dh [force/length]
  double tangential_stiffness;  // K_T [force/length]
};

}  // namespace staircase::contact
