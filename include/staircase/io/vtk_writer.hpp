#pragma once
// Snapshots for ParaView: VTK XML PolyData (.vtp, ASCII) and a .pvd collection indexing them by time.
//   grains:   one point per grain centre (with a vertex cell, so it draws without filters); point
//             data radius, velocity, spin (3 components; 2D: (0, 0, w)), id, and a rattler flag if
//             given. Use a Glyph filter scaled by "radius" to see disks or spheres.
//   contacts: one line per force-carrying contact (F_N > 0 at the last step), from the centre of i
//             to i + l, with l the branch vector including the periodic image (so lines across a
//             periodic boundary do not span the cell); a grain-wall contact is drawn from the centre
//             to the contact point. Cell data: normal_force, tangential_force (|F_T|), sliding, wall.
//   cell:     the outline of the cell (the parallelogram or parallelepiped spanned by H).
// 2D systems are written in the plane z = 0. Numbers are written in the shortest form that reads
// back to the same double.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::io {

// rattlers: empty, or one flag per grain (written as point data "rattler").
template <int D>
std::string format_grains_vtp(const state::System<D>& system, std::span<const std::uint8_t> rattlers = {});
template <int D>
std::string format_contacts_vtp(const state::System<D>& system);
template <int D>
std::string format_cell_vtp(const state::System<D>& system);

template <int D>
void write_grains_vtp(const std::filesystem::path& path, const state::System<D>& system,
                      std::span<const std::uint8_t> rattlers = {});
template <int D>
void write_contacts_vtp(const std::filesystem::path& path, const state::System<D>& system);
template <int D>
void write_cell_vtp(const std::filesystem::path& path, const state::System<D>& system);

// A time series in one folder: add() writes grains_NNNN.vtp, contacts_NNNN.vtp and cell_NNNN.vtp
// (NNNN the snapshot index, from 0) and rewrites <name>.pvd atomically, so that ParaView can open
// the series while the run goes on. The folder is created if needed.
class VtkSeries {
 public:
  explicit VtkSeries(std::filesystem::path folder, std::string name = "series");
  // Continues a series whose snapshots at these times are already in the folder (a resumed run).
  VtkSeries(std::filesystem::path folder, std::string name, std::vector<double> times);

  template <int D>
  void add(double time, const state::System<D>& system, std::span<const std::uint8_t> rattlers = {});

  std::size_t size() const { return times_.size(); }
  const std::vector<double>& times() const { return times_; }
  std::filesystem::path collection_path() const { return folder_ / (name_ + ".pvd"); }
  static std::string snapshot_name(std::string_view part, std::size_t index);

 private:
  void write_collection() const;

  std::filesystem::path folder_;
  std::string name_;
  std::vector<double> times_;
};

}  // namespace staircase::io
