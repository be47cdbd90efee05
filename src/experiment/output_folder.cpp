#include "staircase/experiment/output_folder.hpp"

#include <vector>

#include <fmt/format.h>

#include "staircase/analysis/coordination.hpp"
#include "staircase/experiment/checkpoint.hpp"
#include "staircase/io/atomic_file.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::experiment {

void prepare_output(const io::Config& c, const std::filesystem::path& out, bool resuming) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw core::InputError(fmt::format("--out {}: cannot create the folder: {}", out.string(), ec.message()));
  std::filesystem::remove(out / "summary.json", ec);  // a stale summary would claim a finished run
  if (!resuming) std::filesystem::remove(checkpoint_path(out), ec);  // nor resume another run
  io::remove_stale_temporaries(out);  // of the atomic writes of a run killed in this folder
  io::write_file_atomically(out / "config.resolved.toml", c.resolved_toml());
}

template <int D>
PreparationRecord prepare_for_test(const io::Config& c, state::System<D>& s, const prep::ProtocolDef& protocol,
                                   const std::filesystem::path& out, const dynamics::StageObserver<D>& observer) {
  const auto prepared = prep::run_protocol<D>(s, protocol, observer);
  PreparationRecord record;
  record.converged = prepared.converged;
  if (!prepared.converged) record.reason = "preparation: " + prepared.reason;
  record.summary = {{"state", std::string(prep::to_string(protocol.state))}, {"converged", prepared.converged},
                    {"reason", prepared.reason}, {"steps", s.steps}, {"phi", analysis::solid_fraction(s)},
                    {"z_star", analysis::coordination(s).z_star}};
  if (c.boolean("output.save_sample")) io::save_sample(out / "prepared.sample", s);
  return record;
}

template PreparationRecord prepare_for_test(const io::Config&, state::System<2>&, const prep::ProtocolDef&,
                                            const std::filesystem::path&, const dynamics::StageObserver<2>&);
template PreparationRecord prepare_for_test(const io::Config&, state::System<3>&, const prep::ProtocolDef&,
                                            const std::filesystem::path&, const dynamics::StageObserver<3>&);

}  // namespace staircase::experiment
