#pragma once
// The result folder of a run, and the preparation that a test runs first when it is given no sample.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "staircase/state/system.hpp"
#include "staircase/io/config.hpp"
#include "staircase/prep/protocol.hpp"

namespace staircase::experiment {

// Creates the folder, empties it of a stale summary (and, unless resuming, of a stale checkpoint;
// when resuming, of the temporaries of atomic writes a kill interrupted), and writes the resolved
// configuration. Throws core::InputError when the folder cannot be created.
void prepare_output(const io::Config& config, const std::filesystem::path& out, bool resuming = false);

struct PreparationRecord {
  bool converged = false;
  std::string reason;        // "preparation: ..." when it did not converge
  nlohmann::json summary;    // summary.json's "preparation"
};

// A test given a generated gas prepares the sample first by the route of sample.state (its stages
// are not rows of the test's curve) and saves it as prepared.sample if output.save_sample.
template <int D>
PreparationRecord prepare_for_test(const io::Config& config, state::System<D>& system, const prep::ProtocolDef& protocol,
                                   const std::filesystem::path& out, const dynamics::StageObserver<D>& observer = {});

}  // namespace staircase::experiment
