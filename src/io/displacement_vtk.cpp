#include "staircase/io/displacement_vtk.hpp"

#include <fmt/format.h>

#include "staircase/io/atomic_file.hpp"

namespace staircase::io {
namespace {

using Out = std::back_insert_iterator<fmt::memory_buffer>;

template <class Range>
void data_array(Out to, std::string_view type, std::string_view name, int components, const Range& values) {
  fmt::format_to(to, "        <DataArray type=\"{}\" Name=\"{}\"", type, name);
  if (components > 1) fmt::format_to(to, " NumberOfComponents=\"{}\"", components);
  fmt::format_to(to, " format=\"ascii\">\n         ");
  for (const auto& v : values) fmt::format_to(to, " {}", v);
  fmt::format_to(to, "\n        </DataArray>\n");
}

template <int D>
void push3(std::vector<double>& out, const Vec<D>& v) {
  for (int a = 0; a < 3; ++a) out.push_back(a < D ? v[a] : 0.0);
}

}  // namespace

template <int D>
std::string format_displacements_vtp(const state::System<D>& s, const analysis::DisplacementField<D>& field) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  std::vector<double> xyz, total, fluctuation;
  std::vector<std::int64_t> connectivity(n), offsets(n);
  for (std::size_t k = 0; k < n; ++k) {
    push3<D>(xyz, p.position(k));
    push3<D>(total, field.displacement[k]);
    push3<D>(fluctuation, field.non_affine[k]);
    connectivity[k] = static_cast<std::int64_t>(k);
    offsets[k] = static_cast<std::int64_t>(k + 1);
  }
  fmt::memory_buffer buffer;
  auto to = std::back_inserter(buffer);
  fmt::format_to(to,
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                 "  <PolyData>\n"
                 "    <Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"0\">\n"
                 "      <PointData Scalars=\"radius\" Vectors=\"non_affine_displacement\">\n",
                 n);
  data_array(to, "Float64", "radius", 1, p.radius);
  data_array(to, "Int64", "id", 1, p.id);
  data_array(to, "Float64", "displacement", 3, total);
  data_array(to, "Float64", "non_affine_displacement", 3, fluctuation);
  fmt::format_to(to, "      </PointData>\n      <Points>\n");
  data_array(to, "Float64", "Points", 3, xyz);
  fmt::format_to(to, "      </Points>\n      <Verts>\n");
  data_array(to, "Int64", "connectivity", 1, connectivity);
  data_array(to, "Int64", "offsets", 1, offsets);
  fmt::format_to(to, "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
  return fmt::to_string(buffer);
}

template <int D>
void write_displacements_vtp(const std::filesystem::path& path, const state::System<D>& s,
                             const analysis::DisplacementField<D>& field) {
  write_file_atomically(path, format_displacements_vtp(s, field));
}

template std::string format_displacements_vtp(const state::System<2>&, const analysis::DisplacementField<2>&);
template std::string format_displacements_vtp(const state::System<3>&, const analysis::DisplacementField<3>&);
template void write_displacements_vtp(const std::filesystem::path&, const state::System<2>&,
                                      const analysis::DisplacementField<2>&);
template void write_displacements_vtp(const std::filesystem::path&, const state::System<3>&,
                                      const analysis::DisplacementField<3>&);

}  // namespace staircase::io
