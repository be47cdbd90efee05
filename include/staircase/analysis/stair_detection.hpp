#pragma once
// The first stair of a stress-controlled loading curve (SIC DEM, docs/theory.md 9.8): the first
// increment whose axial strain step exceeds `ratio` times the typical step of the increments just
// before it (their median over `window` increments). In regime I the steps of equal load increments
// change slowly (the type I response is smooth: successive steps differ by a few per cent); a
// rearrangement of the network shows as a step many times larger. The median, not the previous
// step alone, so that a small jump just before the stair does not hide it.
//
// The stair happens within the increment (q_before, q]: the SEM's q1 on the same sample, the last
// load of a stable equilibrium of the network, is to be compared with q_before.
//
// A rearrangement can also be so slow that its increment does not reach equilibrium within the
// step budget, and the test ends there: the increment is then given as unfinished, with the strain
// when the budget ran out. Its step so far is a lower bound of the one it was taking, so if it
// already exceeds `ratio` times the typical step it is the stair (found, unfinished).
//
// A rearrangement is also a dynamic event: grains that lose their equilibrium accelerate, and the
// kinetic energy peak of that increment's relaxation (column peak_kinetic_energy) jumps by orders
// of magnitude over the peaks of the increments before it, which come from the load step alone and
// change slowly. In a soft state a rearrangement of a few grains moves the wall by a fraction of one
// increment's elastic step, so on its strain alone it hides while its kinetic energy peak stands
// orders of magnitude out (theory 10.3.3): the burst is the first increment whose peak exceeds
// `ratio` times the median peak of the `window` before it.
#include <optional>
#include <string_view>
#include <vector>

namespace staircase::analysis {

struct FirstStair {
  bool found = false;
  double q = 0.0;            // the load of the increment that jumps
  double q_before = 0.0;     // the load of the last state before it
  double strain_step = 0.0;  // its axial strain step
  double typical_step = 0.0; // the median step of the increments before it
  bool unfinished = false;   // the stair is the increment that did not reach equilibrium
};

struct FirstBurst {
  bool found = false;
  double q = 0.0;               // the load of the increment whose kinetic energy peak jumps
  double q_before = 0.0;        // the load of the last state before it
  double peak_energy = 0.0;     // its peak kinetic energy of the grains
  double typical_energy = 0.0;  // the median peak of the increments before it
};

// The loading increment that did not reach equilibrium: its load and the axial strain at the end of
// its step budget.
struct UnfinishedIncrement {
  double q = 0.0;
  double eps_1 = 0.0;
};

// q and eps_1 of the loading branch, in order (at least window + 2 rows for a stair to be found).
FirstStair first_stair(const std::vector<double>& q, const std::vector<double>& eps_1, double ratio = 5.0,
                       int window = 10, std::optional<UnfinishedIncrement> unfinished = std::nullopt);

// The same on the first loading branch of a curve.csv text (columns q_over_p, eps_1 and stage;
// the rows of stage "loading" up to the first other stage). q in units of P, as the column.
// unfinished: the increment after the last row of that branch, if it did not reach equilibrium.
FirstStair first_stair_of_curve(std::string_view csv, double ratio = 5.0, int window = 10,
                                std::optional<UnfinishedIncrement> unfinished = std::nullopt);

// q and the peak kinetic energy of each increment of the loading branch, in order. An increment
// with no motion (a zero peak) gives no typical value; the median is over the positive peaks.
FirstBurst first_burst(const std::vector<double>& q, const std::vector<double>& peak_kinetic_energy, double ratio = 100.0,
                       int window = 10);

// The same on the first loading branch of a curve.csv text (columns q_over_p, peak_kinetic_energy
// and stage).
FirstBurst first_burst_of_curve(std::string_view csv, double ratio = 100.0, int window = 10);

}  // namespace staircase::analysis
