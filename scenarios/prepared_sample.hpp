#pragma once
// A sample prepared as `staircase run` prepares one: the experiment keys given as --set lines over
// the embedded defaults, the gas of sample.n grains, then the protocol of sample.state. Strains are
// measured from the prepared cell. Throws when the preparation does not reach equilibrium.
#include <stdexcept>
#include <string>
#include <vector>

#include "staircase/experiment/protocol_config.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/prep/protocol.hpp"

namespace staircase::scenarios {

template <int D>
state::System<D> prepared_sample(const std::vector<std::string>& settings) {
  const auto config = io::Config::parse("", "test", settings);
  auto s = experiment::build_system<D>(config);
  const auto outcome = prep::run_protocol<D>(s, experiment::protocol_from<D>(config, s));
  if (!outcome.converged) throw std::runtime_error("preparation failed: " + outcome.reason);
  s.cell.h_start = s.cell.h;
  return s;
}

}  // namespace staircase::scenarios
