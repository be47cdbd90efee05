#include "staircase/io/lammps_data.hpp"

#include <cctype>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"
#include "text_reader.hpp"

namespace staircase::io {
namespace {

using detail::Fields;
using detail::LineReader;

struct Line {
  std::string_view content;  // before '#', trimmed
  std::string_view comment;  // after '#', trimmed
};

Line split_comment(std::string_view raw) {
  const std::size_t hash = raw.find('#');
  if (hash == std::string_view::npos) return {detail::trim(raw), {}};
  return {detail::trim(raw.substr(0, hash)), detail::trim(raw.substr(hash + 1))};
}

bool starts_section(std::string_view content) {
  return !content.empty() && std::isalpha(static_cast<unsigned char>(content.front()));
}

// Header counts that atom_style sphere never needs; accepted only when zero.
bool is_unused_count(std::string_view keyword) {
  static const char* const unused[] = {"bonds", "angles", "dihedrals", "impropers", "bond types", "angle types",
                                       "dihedral types", "improper types", "extra bond per atom",
                                       "extra angle per atom", "extra dihedral per atom", "extra improper per atom",
                                       "extra special per atom", "ellipsoids", "lines", "triangles", "bodies"};
  for (const char* u : unused)
    if (keyword == u) return true;
  return false;
}

// Section keywords of LAMMPS data files: a line starting with a letter ends the header only if it is
// one of these; anything else there is a malformed header line.
bool is_lammps_section(std::string_view content) {
  static const char* const sections[] = {
      "Atoms", "Velocities", "Masses", "Ellipsoids", "Lines", "Triangles", "Bodies", "Bonds", "Angles", "Dihedrals",
      "Impropers", "Pair Coeffs", "PairIJ Coeffs", "Bond Coeffs", "Angle Coeffs", "Dihedral Coeffs",
      "Improper Coeffs", "BondBond Coeffs", "BondAngle Coeffs", "MiddleBondTorsion Coeffs", "EndBondTorsion Coeffs",
      "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs", "BondBond13 Coeffs", "AngleAngle Coeffs"};
  for (const char* s : sections)
    if (content == s) return true;
  return false;
}

struct Header {
  std::int64_t atoms = -1;
  std::size_t atoms_line = 0;
  std::int64_t atom_types = -1;
  std::array<bool, 3> box_given{};
  Vec<3> lo = Vec<3>(-0.5, -0.5, -0.5);  // LAMMPS defaults
  Vec<3> hi = Vec<3>(0.5, 0.5, 0.5);
};

void read_header_line(std::string_view content, LineReader& r, Header& h) {
  Fields f(content, r);
  std::vector<std::string_view> numbers;
  while (f.remaining() > 0) {
    double ignored;
    if (!detail::parse_real(f.peek(), ignored)) break;
    numbers.push_back(f.word("number"));
  }
  std::string keyword;
  while (f.remaining() > 0) {
    if (!keyword.empty()) keyword += ' ';
    keyword += f.word("keyword");
  }
  Fields values(content, r);  // re-read the numbers with range checks and field names
  const auto expect_numbers = [&](std::size_t n) {
    if (numbers.size() != n)
      r.fail(fmt::format("header line '{}': expected {} number{} before '{}', found {}", content, n, n == 1 ? "" : "s",
                         keyword, numbers.size()));
  };
  if (keyword == "atoms") {
    expect_numbers(1);
    h.atoms = values.integer("atom count", 0, std::numeric_limits<std::uint32_t>::max());
    h.atoms_line = r.line_number();
  } else if (keyword == "atom types") {
    expect_numbers(1);
    h.atom_types = values.integer("atom type count", 1, std::numeric_limits<int>::max());
  } else if (keyword == "xlo xhi" || keyword == "ylo yhi" || keyword == "zlo zhi") {
    expect_numbers(2);
    const int axis = keyword[0] - 'x';
    const double lo = values.real(fmt::format("{}lo", keyword[0]));
    const double hi = values.real(fmt::format("{}hi", keyword[0]));
    if (!(hi > lo)) r.fail(fmt::format("box '{}': expected {}lo < {}hi, found {} {}", keyword, keyword[0], keyword[0], lo, hi));
    if (h.box_given[static_cast<std::size_t>(axis)])
      r.fail(fmt::format("a second '{}' line: the box of each axis is given once", keyword));
    h.lo[axis] = lo;
    h.hi[axis] = hi;
    h.box_given[static_cast<std::size_t>(axis)] = true;
  } else if (keyword == "xy xz yz") {
    expect_numbers(3);
    const double xy = values.real("xy"), xz = values.real("xz"), yz = values.real("yz");
    if (xy != 0.0 || xz != 0.0 || yz != 0.0)
      r.fail(fmt::format("triclinic box (tilt xy xz yz = {} {} {}) is not supported: expected 0 0 0, an orthogonal box",
                         xy, xz, yz));
  } else if (is_unused_count(keyword)) {
    expect_numbers(1);
    if (values.integer(keyword, 0, std::numeric_limits<std::int64_t>::max()) != 0)
      r.fail(fmt::format("'{}' must be 0 for atom_style sphere, found '{}'", keyword, numbers[0]));
  } else {
    r.fail(fmt::format("unrecognised header line '{}': expected 'N atoms', 'K atom types', 'lo hi xlo xhi' "
                       "(or ylo yhi, zlo zhi) or 'xy xz yz'",
                       content));
  }
}

// Reads the next n data lines of a section; calls parse(fields, line number) for each.
template <class Parse>
void read_section(LineReader& r, std::string_view name, std::int64_t n, Parse&& parse) {
  std::int64_t got = 0;
  std::string_view raw;
  while (got < n) {
    if (!r.next(raw))
      r.fail(fmt::format("the file ends after {} of the {} lines of the {} section", got, n, name));
    const Line line = split_comment(raw);
    if (line.content.empty()) continue;
    if (starts_section(line.content))
      r.fail(fmt::format("section {} has {} lines, expected {} (the count given in the header); found '{}'", name, got,
                         n, line.content));
    Fields f(line.content, r);
    parse(f);
    ++got;
  }
}

}  // namespace

LammpsData parse_lammps_data(std::string_view text, const std::string& source) {
  LineReader r(text, source);
  std::string_view raw;
  if (!r.next(raw)) r.fail("empty file: expected a LAMMPS data file (title line, header, Atoms section)");

  Header h;
  while (r.next(raw)) {
    const Line line = split_comment(raw);
    if (line.content.empty()) continue;
    if (is_lammps_section(line.content)) {
      r.unread();
      break;
    }
    read_header_line(line.content, r, h);
  }
  const std::size_t header_end = r.line_number() + 1;
  if (h.atoms < 0) r.fail_at(header_end, "the header has no 'N atoms' line");
  if (h.atom_types < 0) r.fail_at(header_end, "the header has no 'K atom types' line");
  if (!h.box_given[0] || !h.box_given[1])
    r.fail_at(header_end, "the header has no 'xlo xhi' or 'ylo yhi' line: expected the box bounds");

  // An Atoms line of atom_style sphere holds seven fields: 14 characters at least. A count the file
  // cannot hold (a typo, a truncated file) is refused before the arrays are allocated.
  constexpr std::size_t kShortestAtomLine = 14;
  if (static_cast<std::size_t>(h.atoms) > text.size() / kShortestAtomLine)
    r.fail_at(h.atoms_line, fmt::format("the header announces {} atoms, more than a file of {} bytes can hold", h.atoms,
                                      text.size()));
  LammpsData data;
  const auto n = static_cast<std::size_t>(h.atoms);
  data.atom_types = static_cast<int>(h.atom_types);
  data.box_lo = h.lo;
  data.box_hi = h.hi;
  data.id.reserve(n);
  data.type.reserve(n);
  data.diameter.reserve(n);
  data.density.reserve(n);
  data.position.reserve(n);
  data.velocity.assign(n, Vec<3>::Zero());
  data.spin.assign(n, Vec<3>::Zero());

  std::unordered_map<std::int64_t, std::size_t> index_of;
  std::vector<std::size_t> atom_line;
  bool atoms_read = false;
  const Vec<3> length = h.hi - h.lo;
  constexpr std::int64_t kMaxId = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kImage = std::numeric_limits<std::int32_t>::max();

  while (r.next(raw)) {
    const Line line = split_comment(raw);
    if (line.content.empty()) continue;
    if (line.content == "Atoms") {
      if (atoms_read) r.fail("a second Atoms section");
      if (!line.comment.empty() && line.comment != "sphere")
        r.fail(fmt::format("Atoms section of style '{}': expected atom_style sphere ('Atoms # sphere')", line.comment));
      read_section(r, "Atoms", h.atoms, [&](Fields& f) {
        if (f.size() != 7 && f.size() != 10)
          r.fail(fmt::format("Atoms line: expected 7 or 10 columns (id type diameter density x y z [ix iy iz]), "
                             "found {}",
                             f.size()));
        const std::int64_t id = f.integer("atom id", 1, kMaxId);
        const int type = static_cast<int>(f.integer("atom type", 1, h.atom_types));
        const double diameter = f.real("diameter");
        if (!(diameter > 0.0)) f.fail("diameter", "a positive number", fmt::format("{}", diameter));
        const double density = f.real("density");
        if (!(density > 0.0)) f.fail("density", "a positive number", fmt::format("{}", density));
        Vec<3> x;
        x[0] = f.real("x");
        x[1] = f.real("y");
        x[2] = f.real("z");
        if (f.remaining() == 3) {
          const char* names[] = {"image flag ix", "image flag iy", "image flag iz"};
          for (int a = 0; a < 3; ++a) {
            const std::int64_t image = f.integer(names[a], -kImage - 1, kImage);
            if (image != 0) x[a] += static_cast<double>(image) * length[a];
          }
        }
        const auto [it, fresh] = index_of.emplace(id, data.id.size());
        if (!fresh) r.fail(fmt::format("atom id {} appears twice (first on line {})", id, atom_line[it->second]));
        atom_line.push_back(r.line_number());
        data.id.push_back(id);
        data.type.push_back(type);
        data.diameter.push_back(diameter);
        data.density.push_back(density);
        data.position.push_back(x);
      });
      atoms_read = true;
    } else if (line.content == "Velocities") {
      if (!atoms_read) r.fail("Velocities section before the Atoms section: expected Atoms first");
      if (data.has_velocities) r.fail("a second Velocities section");
      std::vector<std::size_t> seen(n, 0);
      read_section(r, "Velocities", h.atoms, [&](Fields& f) {
        if (f.size() != 7) r.fail(fmt::format("Velocities line: expected 7 columns (id vx vy vz wx wy wz), found {}", f.size()));
        const std::int64_t id = f.integer("atom id", 1, kMaxId);
        const auto it = index_of.find(id);
        if (it == index_of.end()) r.fail(fmt::format("velocity of atom id {}, which the Atoms section does not list", id));
        if (seen[it->second] != 0) r.fail(fmt::format("velocity of atom id {} given twice (first on line {})", id, seen[it->second]));
        seen[it->second] = r.line_number();
        const char* names[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
        for (int a = 0; a < 3; ++a) data.velocity[it->second][a] = f.real(names[a]);
        for (int a = 0; a < 3; ++a) data.spin[it->second][a] = f.real(names[3 + a]);
      });
      data.has_velocities = true;
    } else if (line.content == "Masses") {
      read_section(r, "Masses", h.atom_types, [&](Fields& f) {
        f.integer("atom type", 1, h.atom_types);
        f.real("mass");
        f.expect_end("'type mass'");
      });
    } else if (!starts_section(line.content)) {
      r.fail(fmt::format("unexpected data line '{}': expected a section keyword (more lines than the header counts?)",
                         line.content));
    } else {
      r.fail(fmt::format("unsupported section '{}': expected Atoms, Velocities or Masses", line.content));
    }
  }
  if (!atoms_read && h.atoms > 0) r.fail_at(r.line_number(), "the file has no Atoms section");
  return data;
}

LammpsData read_lammps_data(const std::filesystem::path& path) {
  return parse_lammps_data(detail::read_text_file(path), path.string());
}

std::string format_lammps_data(const LammpsData& d) {
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  fmt::format_to(to, "LAMMPS data file written by staircase (atom_style sphere)\n\n");
  fmt::format_to(to, "{} atoms\n{} atom types\n\n", d.size(), d.atom_types);
  const char* axes[] = {"xlo xhi", "ylo yhi", "zlo zhi"};
  for (int a = 0; a < 3; ++a) fmt::format_to(to, "{:.17g} {:.17g} {}\n", d.box_lo[a], d.box_hi[a], axes[a]);
  fmt::format_to(to, "\nAtoms # sphere\n\n");
  for (std::size_t k = 0; k < d.size(); ++k) {
    const Vec<3>& x = d.position[k];
    fmt::format_to(to, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 0 0 0\n", d.id[k], d.type[k], d.diameter[k],
                   d.density[k], x[0], x[1], x[2]);
  }
  if (d.has_velocities) {
    fmt::format_to(to, "\nVelocities\n\n");
    for (std::size_t k = 0; k < d.size(); ++k) {
      const Vec<3>& v = d.velocity[k];
      const Vec<3>& w = d.spin[k];
      fmt::format_to(to, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", d.id[k], v[0], v[1], v[2], w[0], w[1],
                     w[2]);
    }
  }
  return fmt::to_string(out);
}

void write_lammps_data(const std::filesystem::path& path, const LammpsData& data) {
  write_file_atomically(path, format_lammps_data(data));
}

template <int D>
state::System<D> system_from_lammps(const LammpsData& data) {
  state::System<D> s;
  Mat<D> h = Mat<D>::Zero();
  for (int a = 0; a < D; ++a) h(a, a) = data.box_hi[a] - data.box_lo[a];
  s.cell.h = h;
  s.cell.h_start = h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  for (std::size_t k = 0; k < data.size(); ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = data.position[k][a] - data.box_lo[a];
    const std::size_t g = s.particles.add(x, 0.5 * data.diameter[k], data.density[k]);
    s.particles.id[g] = data.id[k];
    s.particles.set_velocity(g, data.velocity[k].template head<D>());
    if constexpr (D == 2) s.particles.w[0][g] = data.spin[k][2];
    else s.particles.set_spin(g, data.spin[k]);
  }
  return s;
}

template <int D>
LammpsData lammps_from_system(const state::System<D>& s) {
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b)
      if (a != b && s.cell.h(a, b) != 0.0)
        throw std::invalid_argument("LAMMPS data: only a rectangular cell (H diagonal) can be written");
  const auto& p = s.particles;
  LammpsData d;
  d.has_velocities = true;
  d.atom_types = 1;
  d.box_lo = Vec<3>::Zero();
  d.box_hi = Vec<3>::Zero();
  for (int a = 0; a < D; ++a) d.box_hi[a] = s.cell.h(a, a);
  if constexpr (D == 2) {
    d.box_lo[2] = -0.5;
    d.box_hi[2] = 0.5;
  }
  const std::size_t n = p.size();
  d.id = p.id;
  d.type.assign(n, 1);
  d.diameter.resize(n);
  d.density.resize(n);
  d.position.assign(n, Vec<3>::Zero());
  d.velocity.assign(n, Vec<3>::Zero());
  d.spin.assign(n, Vec<3>::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    d.diameter[k] = 2.0 * p.radius[k];
    d.density[k] = p.mass[k] / geometry::Particles<D>::grain_volume(p.radius[k]);
    d.position[k].template head<D>() = p.position(k);
    d.velocity[k].template head<D>() = p.velocity(k);
    if constexpr (D == 2) d.spin[k][2] = p.w[0][k];
    else d.spin[k] = p.spin(k);
  }
  return d;
}

template state::System<2> system_from_lammps<2>(const LammpsData&);
template state::System<3> system_from_lammps<3>(const LammpsData&);
template LammpsData lammps_from_system<2>(const state::System<2>&);
template LammpsData lammps_from_system<3>(const state::System<3>&);

}  // namespace staircase::io
