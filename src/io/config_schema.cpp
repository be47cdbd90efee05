// The table of every experiment key. Order here is the order of config.resolved.toml and docs.
#include "staircase/io/config.hpp"

namespace staircase::io {

const std::vector<KeyInfo>& config_schema() {
  using T = ValueType;
  static const std::vector<KeyInfo> table = {
      // sample
      {"sample.from", T::text, "path", std::string(""), std::string(""),
       "start from this file: a staircase sample (.sample) or a LAMMPS data file (.data, atom_style sphere); "
       "empty: generate a random gas"},
      {"sample.position_jitter", T::real, "-", 0.0, 0.0,
       "with sample.from: every grain coordinate moved by a uniform random amount of at most this many largest "
       "diameters (sample.seed draws them); a perturbation at the level of rounding, to check that a result "
       "does not depend on it",
       {}, false, true},
      {"sample.dim", T::integer, "-", 2LL, 2LL, "space dimension (2: disks, 3: spheres); picks the 2D or 3D defaults; taken from sample.from when not set", {}, true},
      {"sample.n", T::integer, "-", 300LL, 1000LL, "number of grains of a generated sample", {}, true},
      {"sample.seed", T::integer, "-", 1LL, 1LL, "seed of the random generator (same seed, same sample)", {}, false, true},
      {"sample.pressure", T::real, "stress", 1.0, 1.0e5,
       "confining pressure P, the stress unit of the experiment (Pa in 3D; force per length in 2D)", {}, true},
      {"sample.diameter", T::real, "length", 1.0, 1.0e-3, "largest grain diameter a", {}, true},
      {"sample.diameter_ratio", T::real, "-", 0.5, 1.0,
       "smallest over largest diameter; diameters uniform in [ratio a, a]", {}, true},
      {"sample.density", T::real, "mass/volume (mass/area in 2D)", 1.0, 2500.0,
       "grain density (per unit thickness in 2D: m = rho pi R^2)", {}, true},
      {"sample.boundary", T::text, "-", std::string("walls"), std::string("periodic"),
       "cell of a generated sample: rigid walls (fixed at 0, mobile at L) or periodic", {"walls", "periodic"}},
      {"sample.state", T::text, "-", std::string("frictionless"), std::string("A"),
       "compress: preparation route (theory 9.4): frictionless (frictionless compression, then contact.friction "
       "with unloaded springs), A (frictionless to sample.low_pressure, then friction and compression), C (A's "
       "frictionless packing dilated, agitated, recompressed with friction), D (compression with friction)",
       {"frictionless", "A", "C", "D"}},
      {"sample.low_pressure", T::real, "stress", 0.0, 1.0e4,
       "compress, states A and C: pressure of the frictionless stage (0: sample.pressure)", {}, false, true},
      {"sample.frictionless_tolerance", T::real, "-", 0.0, 0.0,
       "compress, states A and C: equilibrium tolerance of the frictionless stage, never below test.tolerance "
       "(0: 3e-2 for A, 0.5 for C, see docs/theory.md 9.4); the saved state always meets test.tolerance", {}, false, true},
      {"sample.pressure_control", T::text, "-", std::string("boundaries"), std::string("boundaries"),
       "compress, set_pressure: how the stages with frictionless contacts hold P once the servo has jammed the "
       "packing: cell_steps (grains relaxed at a fixed cell, the cell then strained by the stress error times a "
       "compliance estimate, until the stresses are within test.tolerance of P with the grains in equilibrium) or "
       "boundaries (stress-driven walls or cell relaxed with the grains; a frictionless packing keeps creeping "
       "under them, see docs/theory.md 9.1)",
       {"cell_steps", "boundaries"}},
      {"sample.dilation", T::real, "-", 0.01, 0.01,
       "compress, state C: relative decrease of the solid fraction by the homothetic dilation", {}, true},
      {"sample.agitation_speed", T::real, "sqrt(P/rho)", 1.0, 1.0,
       "compress, state C: rms speed of the random velocities of the agitation, in units of "
       "sqrt(low pressure / density)", {}, true},
      {"sample.agitation_time", T::real, "a / speed", 20.0, 20.0,
       "compress, state C: duration of the agitation at constant volume, in flights of one diameter at "
       "the agitation speed", {}, true},
      {"sample.compression_inertial_number", T::real, "-", 5.0e-2, 5.0e-2,
       "compress: largest inertial number of the strain-rate servo that compresses the gas (I = rate sqrt(m/P) "
       "in 2D, rate sqrt(m/(a P)) in 3D, P the target of the stage)", {}, true},
      {"sample.gas_fraction", T::real, "-", 0.5, 0.3, "solid fraction of the initial random gas", {}, true},
      {"sample.preparation_max_steps", T::integer, "-", 0LL, 0LL,
       "compress, set_pressure: budget of time steps of each preparation stage that must end in equilibrium "
       "(0: test.max_steps); apart from the test's, so that a test can give its increments a short budget "
       "without losing the samples whose preparation is long",
       {}, false, true},
      // contact
      {"contact.law", T::text, "-", std::string("linear"), std::string("hertz_mindlin"),
       "contact law: linear Cundall-Strack springs or simplified Hertz-Mindlin", {"linear", "hertz_mindlin"}},
      {"contact.kappa", T::real, "-", 1.0e5, 1.0e4,
       "linear law: stiffness number, K_N = kappa P (2D) or kappa P a (3D)", {}, true},
      {"contact.normal_stiffness", T::real, "force/length", 0.0, 0.0,
       "linear law: K_N given directly (0: from contact.kappa)", {}, false, true},
      {"contact.stiffness_ratio", T::real, "-", 0.5, 0.5, "linear law: K_T / K_N", {}, false, true},
      {"contact.young_modulus", T::real, "stress", 70.0e9, 70.0e9, "Hertz-Mindlin: Young modulus E of the grains", {}, true},
      {"contact.poisson_ratio", T::real, "-", 0.3, 0.3, "Hertz-Mindlin: Poisson ratio nu of the grains"},
      {"contact.friction", T::real, "-", 0.25, 0.3, "Coulomb friction coefficient mu between grains", {}, false, true},
      {"contact.wall_friction", T::real, "-", 0.0, 0.0, "friction coefficient between grains and walls", {}, false, true},
      {"contact.damping", T::real, "-", 0.1, 0.1,
       "normal viscous damping zeta, fraction of the critical damping of the contact", {}, false, true},
      {"contact.clip_attraction", T::boolean, "-", true, true, "clip the total normal force at zero (no attraction)"},
      // integration
      {"integration.time_step", T::real, "time", 0.0, 0.0, "time step (0: time_step_fraction of the shortest contact period)", {}, false, true},
      {"integration.time_step_fraction", T::real, "-", 0.02, 0.02,
       "time step as a fraction of the shortest contact period 2 pi sqrt(m_eff / K_N)", {}, true},
      {"integration.skin", T::real, "a", 0.15, 0.2, "Verlet skin, in largest diameters", {}, true},
      {"integration.threads", T::integer, "-", 0LL, 0LL, "OpenMP threads (0: OMP_NUM_THREADS or all cores)", {}, false, true},
      // boundary
      {"boundary.mass_factor", T::real, "-", 1.0, 1.0,
       "mass of a mobile wall (or cell component) in units of the mass of one layer of grains, m_mean N^((d-1)/d)", {}, true},
      {"boundary.damping_ratio", T::real, "-", 0.5, 0.5,
       "viscous damping of a wall (or cell component), fraction of critical for the sample stiffness K_N N^((d-2)/d)",
       {}, false, true},
      // test
      {"test.kind", T::text, "-", std::string("compress"), std::string("compress"),
       "measure: measure the sample as given; compress: prepare a packing at sample.pressure by the route "
       "sample.state; set_pressure: bring a packing (sample.from) to sample.pressure quasistatically; "
       "biaxial_sic: stress-increment biaxial test; triaxial_src: strain-rate triaxial test (both start from "
       "sample.from, or prepare a sample first); run: integrate test.steps steps with the boundaries held; "
       "sem: loading path by the static elastoplastic method, to q1 (2D biaxial with walls, 3D triaxial in a periodic cell); moduli: elastic moduli from "
       "the stiffness matrix; yield: limit analysis, the largest deviator q_u that admissible contact forces on the "
       "network can balance (these three start from sample.from, or prepare a sample first)",
       {"measure", "compress", "set_pressure", "biaxial_sic", "triaxial_src", "run", "sem", "moduli", "yield"}},
      {"test.tolerance", T::real, "-", 1.0e-5, 1.0e-4,
       "equilibrium tolerance: forces < tol P a^(d-1), torques < tol P a^d, stresses within tol P", {}, true},
      {"test.max_steps", T::integer, "-", 4000000LL, 4000000LL,
       "budget of time steps of each stage that must end in equilibrium (compression, pressure step, SIC increment)",
       {}, true},
      {"test.check_interval", T::integer, "-", 200LL, 200LL, "time steps between equilibrium checks and curve rows", {}, true},
      {"test.inertial_number", T::real, "-", 1.0e-3, 1.0e-3,
       "triaxial_src: inertial number of the axial strain rate (I = rate sqrt(m/P) in 2D, rate sqrt(m/(a P)) in 3D)",
       {}, true},
      {"test.strain_rate", T::real, "1/time", 0.0, 0.0,
       "triaxial_src: axial strain rate given directly (0: from test.inertial_number)", {}, false, true},
      {"test.max_axial_strain", T::real, "-", 0.02, 0.02, "triaxial_src: the test ends at this axial strain", {}, true},
      {"test.record_interval", T::real, "-", 1.0e-4, 1.0e-4, "triaxial_src: axial strain between rows of curve.csv", {}, true},
      {"test.boundary_mass_factor", T::real, "-", 0.01, 0.01,
       "triaxial_src: mass of the lateral walls or cell components during the test, as boundary.mass_factor; "
       "light, so that the lateral stress follows the dilatancy of the sample", {}, true},
      {"test.boundary_damping_ratio", T::real, "-", 0.1, 0.1,
       "triaxial_src: their damping during the test, as boundary.damping_ratio (the lateral stress lags P by "
       "about this damping times the lateral strain rate)", {}, false, true},
      {"test.sic_boundary_damping_ratio", T::real, "-", 0.0, 0.0,
       "biaxial_sic: viscous damping of the walls during the test, as boundary.damping_ratio; 0: none, the FIRE "
       "quench alone removes their energy (a viscous wall crawls through a slow rearrangement, theory 9.8); with "
       "test.relaxation = \"dynamics\" give it a value (0.5: that of the preparation)",
       {}, false, true},
      {"test.dq_over_p", T::real, "-", 1.0e-3, 1.0e-3,
       "biaxial_sic: deviator increment dq / P (at most 1e6 increments up to test.max_q_over_p, unloading branches "
       "included); sem: interval of q / P between rows of curve.csv", {}, true},
      {"test.max_q_over_p", T::real, "-", 1.0, 1.0, "biaxial_sic, sem: the test ends when q / P reaches this", {}, true},
      {"test.start_q_over_p", T::real, "-", 0.0, 0.0,
       "biaxial_sic: the deviator q / P that sample.from already carries (a state saved under load, e.g. the "
       "final.sample of a SIC test): the increments go on from it, so that a test can be continued with a finer "
       "test.dq_over_p near q1 (the sample's q must match to 1e-3)", {}, false, true},
      {"test.sic_max_axial_strain", T::real, "-", 0.0, 0.0,
       "biaxial_sic: the test also ends, complete, at the first equilibrium state whose axial strain reaches this "
       "(a strain range for ensembles, before any peak; 0: only test.max_q_over_p ends it)", {}, false, true},
      {"test.sliding_rule", T::text, "-", std::string("non-associated"), std::string("non-associated"),
       "sem: flow rule of sliding contacts: non-associated (Coulomb slider, no dilatancy) or associated "
       "(dilatancy angle equal to the friction angle)",
       {"non-associated", "associated"}},
      {"test.stiffness_spring", T::boolean, "-", true, true, "sem, moduli: spring part of the stiffness matrix"},
      {"test.stiffness_geometric", T::boolean, "-", true, true,
       "sem: geometric part of the stiffness matrix (turn of the normals, change of the levers; order P)"},
      {"test.stiffness_load", T::boolean, "-", true, true,
       "sem: load-stiffness terms of the stress-controlled walls (order P)"},
      {"test.sem_divergence", T::real, "-", 1.0e4, 1.0e4,
       "sem: q1 is declared when the axial compliance exceeds this many times its initial value, or when a "
       "grain moves this many times as much as the axial wall along the response (a local mechanism)",
       {}, true},
      {"test.sem_gap_pairs", T::real, "-", 1.0e-2, 1.0e-2,
       "sem, non-associated: pairs of network grains (and grains and walls) closer than this many largest "
       "diameters join the network as open contacts and close when their gap does (contact creation); 0: none",
       {}, false, true},
      {"test.sem_wedged_rattlers", T::boolean, "-", true, true,
       "sem, non-associated: rattlers (and grains that leave the network) are pushed out of the network's way "
       "at every step and rejoin it when it wedges them (two contacts closing on them from opposite sides "
       "within the friction cones, or no way out); false: pushed back at records only, never rejoining"},
      {"test.stair_ratio", T::real, "-", 5.0, 5.0,
       "biaxial_sic: the first stair (summary first_stair_q_over_p) is the first increment whose axial strain "
       "step exceeds this many times the median step of the 10 increments before it",
       {}, true},
      {"test.burst_ratio", T::real, "-", 100.0, 100.0,
       "biaxial_sic: the first burst (summary first_burst_q_over_p) is the first increment whose peak kinetic "
       "energy of the grains exceeds this many times the median peak of the 10 increments before it (a "
       "rearrangement too small to show in the strain step)",
       {}, true},
      {"test.pyramid_faces", T::integer, "-", 8LL, 8LL,
       "yield, 3D: faces of the pyramid inscribed in the Coulomb cone (q_u is then a lower bound; the "
       "circumscribed pyramid gives qu_over_p_upper)", {}, true},
      {"test.orthogonal_cell", T::boolean, "-", false, false,
       "yield, 3D: the cell keeps its right angles, as in triaxial_src and sem (normal strains only: the shear "
       "stresses react freely), so that q_u bounds those tests' q; false: the shear stresses are prescribed zero"},
      {"test.limit_check", T::boolean, "-", false, false,
       "yield: also solve the dual, kinematic LP (collapse mechanisms, upper-bound theorem) on the same network: "
       "qu_over_p_kinematic, qu_duality_gap and limit_mechanism.csv"},
      {"test.max_events", T::integer, "-", 10000000LL, 10000000LL, "sem: budget of events (status changes)", {}, true},
      {"test.equilibrium_correction", T::boolean, "-", false, false,
       "sem: Newton corrections after every linear step and event down to the rounding floor, each step booked "
       "from one equilibrium state to the next, so that the energy balance residual falls like the square of "
       "the step (with test.energy_step_budget: to round-off); about 1.5 times the solves (false: corrections "
       "to 0.1 test.tolerance between records, 1e-3 at records)"},
      {"test.energy_step_budget", T::real, "-", 0.0, 0.0,
       "sem, with test.equilibrium_correction: the linear steps are cut so that each leaves an energy "
       "residual below this fraction of its work (1e-11: the energy balance at round-off, about twice the "
       "solves of the uncorrected path; 0: from event to event)", {}, false, true},
      {"test.unload_at", T::text, "-", std::string(""), std::string(""),
       "biaxial_sic: values of q/P, triaxial_src: axial strains, where the load is reversed; comma-separated, "
       "ascending (empty: none)"},
      {"test.unload_by", T::real, "-", 0.0, 0.0,
       "decrease of each unloading branch: of q/P (biaxial_sic) or of the axial strain (triaxial_src)", {}, false, true},
      {"test.damping", T::real, "-", 0.1, 0.1,
       "biaxial_sic, triaxial_src: normal viscous damping zeta during the test (contact.damping is that of the "
       "preparation)", {}, false, true},
      {"test.ncc", T::boolean, "-", false, false,
       "biaxial_sic, triaxial_src: no contact creation, only the contacts present at the start of the test"},
      {"test.relaxation", T::text, "-", std::string("fire"), std::string("fire"),
       "relaxation to equilibrium (compress, set_pressure, biaxial_sic): FIRE quench (fast) or the plain damped "
       "dynamics",
       {"fire", "dynamics"}},
      {"test.fire_time_step_factor", T::real, "-", 6.0, 6.0,
       "FIRE: longest time step, in units of the integration time step", {}, true},
      {"test.pressure_ratio", T::real, "-", 2.0, 2.0,
       "set_pressure and state A: the pressure changes by factors of at most this, each relaxed to equilibrium",
       {}, true},
      {"test.steps", T::integer, "-", 1000LL, 1000LL, "run: number of time steps", {}, true},
      // output
      {"output.vtk", T::boolean, "-", true, true, "write VTK snapshots (grains and contact forces) and a .pvd series"},
      {"output.vtk_interval", T::integer, "-", 0LL, 0LL, "time steps between snapshots (0: first and last only)", {}, false, true},
      {"output.checkpoint_interval", T::integer, "-", 0LL, 0LL,
       "biaxial_sic, triaxial_src: time steps between checkpoints (DIR/checkpoint.json, for run --resume DIR), each "
       "taken at the first increment end (biaxial_sic) or row (triaxial_src) after the interval; 0: none",
       {}, false, true},
      {"output.indeterminacy", T::boolean, "-", true, false,
       "biaxial_sic, triaxial_src, sem: curve.csv columns indeterminacy and mechanisms (h and k of the contact "
       "network, one sparse QR per row), and the summary keys of the final state (every test kind); off in 3D "
       "by default: 0.15 s for 4900 disks, about a minute for 4000 beads"},
      {"output.save_sample", T::boolean, "-", true, true, "save the final state as DIR/final.sample"},
      {"output.lammps_data", T::boolean, "-", false, false,
       "also write the final grains as DIR/final.data (LAMMPS atom_style sphere, for LAMMPS, LIGGGHTS, OVITO)"},
      {"output.progress", T::text, "-", std::string("auto"), std::string("auto"),
       "progress line on the terminal: auto (only when stderr is a terminal), on, off", {"auto", "on", "off"}},
  };
  return table;
}

const std::string& embedded_default_experiment() {
  static const std::string text = R"(# Embedded default: prepare a small 2D packing (frictionless compression of 400 disks between
# walls to P, kappa = 1e4, tolerance 1e-5), set friction 0.25 and measure it.
[sample]
n = 400

[contact]
kappa = 1.0e4

[test]
kind = "compress"
tolerance = 1.0e-5
)";
  return text;
}

}  // namespace staircase::io
