#pragma once
// The grains of a state with their displacement from an earlier state, as VTK XML PolyData (.vtp,
// ASCII): one point per grain centre with a vertex cell; point data radius, id, displacement and
// non_affine_displacement (3 components; 2D in the plane z = 0). For ParaView: Glyph by
// "non_affine_displacement" (arrows) or colour by its magnitude.
#include <filesystem>
#include <string>

#include "staircase/analysis/displacement_field.hpp"

namespace staircase::io {

template <int D>
std::string format_displacements_vtp(const state::System<D>& to, const analysis::DisplacementField<D>& field);

template <int D>
void write_displacements_vtp(const std::filesystem::path& path, const state::System<D>& to,
                             const analysis::DisplacementField<D>& field);

}  // namespace staircase::io
