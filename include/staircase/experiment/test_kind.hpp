#pragma once
// The kind of an experiment (key test.kind), read once from the configuration: the runners branch
// on it, not on its text.
#include <string_view>

#include "staircase/io/config.hpp"

namespace staircase::experiment {

enum class TestKind { measure, compress, set_pressure, biaxial_sic, triaxial_src, run, sem, moduli, yield };

// test.kind of a parsed configuration (the schema admits only the names of TestKind).
TestKind test_kind(const io::Config& config);

// The name of the kind in test.kind, summary.json ("test") and checkpoint.json.
std::string_view to_string(TestKind kind);

// Stress-increment or strain-rate loading of a sample: prepared first unless sample.from, curve
// rows of the test only, checkpoints.
constexpr bool is_loading_test(TestKind kind) { return kind == TestKind::biaxial_sic || kind == TestKind::triaxial_src; }

// Computed from the stiffness matrix of the contact network, without dynamics (run_static.hpp).
constexpr bool is_static_test(TestKind kind) {
  return kind == TestKind::sem || kind == TestKind::moduli || kind == TestKind::yield;
}

// A preparation of the sample by the dynamics: its stages are the rows of curve.csv.
constexpr bool is_preparation_test(TestKind kind) { return kind == TestKind::compress || kind == TestKind::set_pressure; }

}  // namespace staircase::experiment
