#pragma once
// LAMMPS data files, atom_style sphere: the exchange format with LAMMPS (reference packings, side by
// side benchmarks). We read what write_data produces: the header counts "N atoms" and "K atom
// types", the box "xlo xhi", "ylo yhi", "zlo zhi" (tilt "xy xz yz" only if zero), a "Masses" section
// (skipped: sphere masses come from density), "Atoms # sphere" with columns
//   id type diameter density x y z [ix iy iz]
// and an optional "Velocities" section "id vx vy vz wx wy wz" (w: angular velocity). Atoms keep the
// order of the file. Bad input throws core::InputError naming the line and what was expected.
//
// Masses. 3D: m = rho pi d^3 / 6. 2D (state::System<2>): the density is read as a mass per unit area and
// m = rho pi r^2 per unit thickness, the convention of theory 1.1 and of LAMMPS's "set density/disc";
// note that LAMMPS itself, unless told density/disc, gives 2D spheres the mass of a 3D sphere.
//
// Writing uses %.17g (every double round-trips exactly) and writes positions as stored with image
// flags 0 0 0: LAMMPS remaps atoms outside a periodic box when it reads the file, and our own reader
// then gives back the same bits.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "staircase/state/system.hpp"

namespace staircase::io {

struct LammpsData {
  std::vector<std::int64_t> id;
  std::vector<int> type;
  std::vector<double> diameter;  // [length]
  std::vector<double> density;   // [mass/length^3]; per area for a 2D system
  std::vector<Vec<3>> position;  // unwrapped with the image flags: x + ix (xhi - xlo)
  std::vector<Vec<3>> velocity;  // zero when the file has no Velocities section
  std::vector<Vec<3>> spin;      // angular velocity
  bool has_velocities = false;
  int atom_types = 1;
  Vec<3> box_lo = Vec<3>::Zero();
  Vec<3> box_hi = Vec<3>::Ones();

  std::size_t size() const { return id.size(); }
};

LammpsData read_lammps_data(const std::filesystem::path& path);
// The same from text already in memory; source names it in error messages.
LammpsData parse_lammps_data(std::string_view text, const std::string& source);

void write_lammps_data(const std::filesystem::path& path, const LammpsData& data);
std::string format_lammps_data(const LammpsData& data);

// A periodic state::System<D> with H = diag(hi - lo) and positions shifted so that lo is the origin; ids,
// velocities and spins are kept (2D: x, y, vx, vy and wz; z is ignored). Contact model, time step
// and skin are left at their defaults for the caller to set.
template <int D>
state::System<D> system_from_lammps(const LammpsData& data);

// The grains of a system (type 1, density m / volume); throws std::invalid_argument if H is not
// diagonal. 2D: z = 0 and zlo zhi = -0.5 0.5.
template <int D>
LammpsData lammps_from_system(const state::System<D>& system);

template <int D>
void write_lammps_data(const std::filesystem::path& path, const state::System<D>& system) {
  write_lammps_data(path, lammps_from_system(system));
}

}  // namespace staircase::io
