#include "staircase/io/vtk_writer.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"

namespace staircase::io {
namespace {

using Out = std::back_insert_iterator<fmt::memory_buffer>;

void open_polydata(Out to, std::size_t points, std::size_t verts, std::size_t lines) {
  fmt::format_to(to,
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                 "  <PolyData>\n"
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"0\">\n",
                 points, verts, lines);
}

void close_polydata(Out to) { fmt::format_to(to, "    </Piece>\n  </PolyData>\n</VTKFile>\n"); }

template <class Range>
void array(Out to, std::string_view type, std::string_view name, int components, const Range& values) {
  fmt::format_to(to, "        <DataArray type=\"{}\" Name=\"{}\"", type, name);
  if (components > 1) fmt::format_to(to, " NumberOfComponents=\"{}\"", components);
  fmt::format_to(to, " format=\"ascii\">\n         ");
  for (const auto& v : values) fmt::format_to(to, " {}", v);
  fmt::format_to(to, "\n        </DataArray>\n");
}

void points(Out to, const std::vector<double>& xyz) {
  fmt::format_to(to, "      <Points>\n");
  array(to, "Float64", "Points", 3, xyz);
  fmt::format_to(to, "      </Points>\n");
}

// Cells of n items with k points each, numbered consecutively.
void topology(Out to, std::string_view tag, std::size_t n, std::size_t k) {
  std::vector<std::int64_t> connectivity(n * k), offsets(n);
  for (std::size_t c = 0; c < n * k; ++c) connectivity[c] = static_cast<std::int64_t>(c);
  for (std::size_t c = 0; c < n; ++c) offsets[c] = static_cast<std::int64_t>((c + 1) * k);
  fmt::format_to(to, "      <{}>\n", tag);
  array(to, "Int64", "connectivity", 1, connectivity);
  array(to, "Int64", "offsets", 1, offsets);
  fmt::format_to(to, "      </{}>\n", tag);
}

template <int D>
void push_point(std::vector<double>& xyz, const Vec<D>& x) {
  for (int a = 0; a < 3; ++a) xyz.push_back(a < D ? x[a] : 0.0);
}

}  // namespace

template <int D>
std::string format_grains_vtp(const state::System<D>& s, std::span<const std::uint8_t> rattlers) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  if (!rattlers.empty() && rattlers.size() != n)
    throw std::invalid_argument(fmt::format("VTK grains: {} rattler flags for {} grains", rattlers.size(), n));
  std::vector<double> xyz, velocity, spin;
  xyz.reserve(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    push_point<D>(xyz, p.position(k));
    push_point<D>(velocity, p.velocity(k));
    if constexpr (D == 2) spin.insert(spin.end(), {0.0, 0.0, p.w[0][k]});
    else push_point<3>(spin, p.spin(k));
  }
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  open_polydata(to, n, n, 0);
  fmt::format_to(to, "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
  array(to, "Float64", "radius", 1, p.radius);
  array(to, "Float64", "velocity", 3, velocity);
  array(to, "Float64", "spin", 3, spin);
  array(to, "Int64", "id", 1, p.id);
  if (!rattlers.empty()) {
    std::vector<int> flags(rattlers.begin(), rattlers.end());
    array(to, "UInt8", "rattler", 1, flags);
  }
  fmt::format_to(to, "      </PointData>\n");
  points(to, xyz);
  topology(to, "Verts", n, 1);
  close_polydata(to);
  return fmt::to_string(out);
}

template <int D>
std::string format_contacts_vtp(const state::System<D>& s) {
  const auto& p = s.particles;
  std::vector<double> xyz, normal, tangential;
  std::vector<int> sliding, wall;
  const auto& pairs = s.pairs;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    if (!(pairs.history.normal_force[c] > 0.0)) continue;
    const std::uint32_t i = pairs.i[c], j = pairs.j[c];
    const Vec<D> xi = p.position(i);
    const Vec<D> l = p.position(j) - xi + s.cell.h * pairs.image_vector(c);
    push_point<D>(xyz, xi);
    push_point<D>(xyz, Vec<D>(xi + l));
    normal.push_back(pairs.history.normal_force[c]);
    tangential.push_back(pairs.history.tangential(c).norm());
    sliding.push_back(pairs.history.sliding[c]);
    wall.push_back(0);
  }
  const auto& walls = s.wall_contacts;
  for (std::size_t c = 0; c < walls.size(); ++c) {
    if (!(walls.history.normal_force[c] > 0.0)) continue;
    const std::uint32_t g = walls.particle[c];
    const int axis = walls.wall[c] / 2;
    const Vec<D> n = Vec<D>::Unit(axis) * (walls.wall[c] % 2 == 1 ? 1.0 : -1.0);
    const Vec<D> x = p.position(g);
    push_point<D>(xyz, x);
    push_point<D>(xyz, Vec<D>(x + p.radius[g] * n));
    normal.push_back(walls.history.normal_force[c]);
    tangential.push_back(walls.history.tangential(c).norm());
    sliding.push_back(walls.history.sliding[c]);
    wall.push_back(1);
  }
  const std::size_t lines = normal.size();
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  open_polydata(to, 2 * lines, 0, lines);
  fmt::format_to(to, "      <CellData Scalars=\"normal_force\">\n");
  array(to, "Float64", "normal_force", 1, normal);
  array(to, "Float64", "tangential_force", 1, tangential);
  array(to, "UInt8", "sliding", 1, sliding);
  array(to, "UInt8", "wall", 1, wall);
  fmt::format_to(to, "      </CellData>\n");
  points(to, xyz);
  topology(to, "Lines", lines, 2);
  close_polydata(to);
  return fmt::to_string(out);
}

template <int D>
std::string format_cell_vtp(const state::System<D>& s) {
  // Corners are the sums of subsets of the columns of H (bit a of the corner index selects column a);
  // an edge joins two corners that differ in one bit.
  constexpr int corners = 1 << D;
  std::vector<double> xyz;
  for (int c = 0; c < corners; ++c)
    for (int e = 0; e < corners; ++e) {
      const int diff = c ^ e;
      if (c > e || (diff & (diff - 1)) != 0 || diff == 0) continue;
      for (int end : {c, e}) {
        Vec<D> x = Vec<D>::Zero();
        for (int a = 0; a < D; ++a)
          if (end & (1 << a)) x += s.cell.h.col(a);
        push_point<D>(xyz, x);
      }
    }
  const std::size_t lines = xyz.size() / 6;
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  open_polydata(to, 2 * lines, 0, lines);
  points(to, xyz);
  topology(to, "Lines", lines, 2);
  close_polydata(to);
  return fmt::to_string(out);
}

template <int D>
void write_grains_vtp(const std::filesystem::path& path, const state::System<D>& s,
                      std::span<const std::uint8_t> rattlers) {
  write_file_atomically(path, format_grains_vtp(s, rattlers));
}
template <int D>
void write_contacts_vtp(const std::filesystem::path& path, const state::System<D>& s) {
  write_file_atomically(path, format_contacts_vtp(s));
}
template <int D>
void write_cell_vtp(const std::filesystem::path& path, const state::System<D>& s) {
  write_file_atomically(path, format_cell_vtp(s));
}

VtkSeries::VtkSeries(std::filesystem::path folder, std::string name)
    : folder_(std::move(folder)), name_(std::move(name)) {
  std::filesystem::create_directories(folder_);
}

VtkSeries::VtkSeries(std::filesystem::path folder, std::string name, std::vector<double> times)
    : VtkSeries(std::move(folder), std::move(name)) {
  times_ = std::move(times);
  write_collection();
}

std::string VtkSeries::snapshot_name(std::string_view part, std::size_t index) {
  return fmt::format("{}_{:04d}.vtp", part, index);
}

template <int D>
void VtkSeries::add(double time, const state::System<D>& s, std::span<const std::uint8_t> rattlers) {
  const std::size_t index = times_.size();
  write_grains_vtp(folder_ / snapshot_name("grains", index), s, rattlers);
  write_contacts_vtp(folder_ / snapshot_name("contacts", index), s);
  write_cell_vtp(folder_ / snapshot_name("cell", index), s);
  times_.push_back(time);
  write_collection();
}

void VtkSeries::write_collection() const {
  fmt::memory_buffer out;
  auto to = std::back_inserter(out);
  fmt::format_to(to, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
  const char* parts[] = {"grains", "contacts", "cell"};
  for (std::size_t k = 0; k < times_.size(); ++k)
    for (int part = 0; part < 3; ++part)
      fmt::format_to(to, "    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", times_[k], part,
                     snapshot_name(parts[part], k));
  fmt::format_to(to, "  </Collection>\n</VTKFile>\n");
  write_file_atomically(collection_path(), fmt::to_string(out));
}

template std::string format_grains_vtp<2>(const state::System<2>&, std::span<const std::uint8_t>);
template std::string format_grains_vtp<3>(const state::System<3>&, std::span<const std::uint8_t>);
template std::string format_contacts_vtp<2>(const state::System<2>&);
template std::string format_contacts_vtp<3>(const state::System<3>&);
template std::string format_cell_vtp<2>(const state::System<2>&);
template std::string format_cell_vtp<3>(const state::System<3>&);
template void write_grains_vtp<2>(const std::filesystem::path&, const state::System<2>&, std::span<const std::uint8_t>);
template void write_grains_vtp<3>(const std::filesystem::path&, const state::System<3>&, std::span<const std::uint8_t>);
template void write_contacts_vtp<2>(const std::filesystem::path&, const state::System<2>&);
template void write_contacts_vtp<3>(const std::filesystem::path&, const state::System<3>&);
template void write_cell_vtp<2>(const std::filesystem::path&, const state::System<2>&);
template void write_cell_vtp<3>(const std::filesystem::path&, const state::System<3>&);
template void VtkSeries::add<2>(double, const state::System<2>&, std::span<const std::uint8_t>);
template void VtkSeries::add<3>(double, const state::System<3>&, std::span<const std::uint8_t>);

}  // namespace staircase::io
