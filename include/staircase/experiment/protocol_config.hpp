#pragma once
// The preparation route and its stages (prep::ProtocolDef) from the experiment keys: sample.state,
// sample.pressure, sample.low_pressure, the agitation of state C, and the compression keys of
// [test]. Rates and speeds given in dimensionless form are turned into the units of the sample here.
#include "staircase/state/system.hpp"
#include "staircase/io/config.hpp"
#include "staircase/prep/protocol.hpp"

namespace staircase::experiment {

// Throws core::InputError for values the schema cannot check alone (low pressure above the target...).
template <int D>
prep::ProtocolDef protocol_from(const io::Config& config, const state::System<D>& system);

}  // namespace staircase::experiment
