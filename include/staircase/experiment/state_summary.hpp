#pragma once
// The part of summary.json that describes a state (theory 8 measurements, the contact model, the
// energy ledger, the run's counters), shared by every kind of experiment; each kind adds its keys.
#include <nlohmann/json.hpp>

#include "staircase/analysis/state_measures.hpp"
#include "staircase/io/config.hpp"

namespace staircase::experiment {

template <int D>
nlohmann::json matrix_json(const Mat<D>& m);
template <int D>
nlohmann::json vector_json(const Vec<D>& v);

template <int D>
nlohmann::json summary_of(state::System<D>& system, const analysis::StateMeasures<D>& m, const io::Config& config,
                          double pressure);

}  // namespace staircase::experiment
