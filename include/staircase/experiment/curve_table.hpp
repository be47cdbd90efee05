#pragma once
// curve.csv: one row per recorded state, the same column names in 2D and 3D (eps_3 and sigma_zz
// only in 3D), documented in docs/formats.md. The table is kept in memory and rewritten atomically,
// so the file on disk is always a whole table.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "staircase/analysis/state_measures.hpp"

namespace staircase::experiment {

// What a loading test knows about the way to a recorded state (0 where it does not apply).
struct RowHistory {
  double peak_kinetic_energy = 0.0;  // largest grain kinetic energy since the previous row
  long long steps = 0;               // time steps since the previous row (SIC: of the increment)
};

template <int D>
class CurveTable {
 public:
  // extra_columns: columns of a particular test (SEM: events, open_contacts, ...), placed before stage.
  CurveTable(std::filesystem::path path, double reference_pressure, std::vector<std::string> extra_columns = {});
  void add(const state::System<D>& system, const analysis::StateMeasures<D>& m, const std::string& stage,
           const RowHistory& history = {}, const std::vector<double>& extra = {});
  void flush();            // rewrites the file now
  void flush_if_stale();   // rewrites it when the last write is older than a few seconds
  std::size_t rows() const { return rows_; }
  // The whole table as written to the file (header and rows), and a table taken back from such a
  // text (a resumed run continues the rows of its checkpoint).
  const std::string& text() const { return text_; }
  void restore(std::string text);

 private:
  std::filesystem::path path_;
  double pressure_;
  std::size_t extra_columns_ = 0;
  std::string text_;
  std::size_t rows_ = 0;
  std::chrono::steady_clock::time_point last_write_;
};

}  // namespace staircase::experiment
