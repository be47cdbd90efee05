#pragma once
// Sample files: the complete state of a state::System<D>, so that a prepared packing can be reused by many
// tests and a run can be continued bit for bit (theory 9.8). The format
// (docs/formats.md, "Sample file") is line-oriented text: a version line, then one keyed line per
// scalar field and one line per grain, pair and wall contact, every double as a C99 hexadecimal float
// ("%a": exact, and locale independent when read back with std::from_chars), and a final FNV-1a 64
// checksum of all preceding bytes. Any mismatch, truncation, unknown version or bad value throws
// core::InputError naming the line.
//
// What is saved besides the grains and the cell: the contact model, the pair and wall-contact lists
// with their history (tangential springs), the forces of the last evaluation (so that the next
// half-kick needs no new evaluation), the energy ledger, the neighbour skin and whether the list was
// frozen (no contact creation).
//
// Continuing a run. A loaded system has no neighbour list yet (nor the per-build pair caches), so
// call resume() or dynamics::prepare() before stepping it. prepare() re-evaluates the forces (springs
// not advanced, but the damping recomputed from the stored velocities, so the forces differ from
// the saved ones by rounding and by the half-step lag of the damping); resume() instead rebuilds the neighbour list (carrying the loaded history by (i, j)) and
// keeps the saved forces, so the next step is the step the saved run would have taken. The
// neighbour list's own state (positions at its last build) is not in the file: bit-identical
// continuation holds when the sample was written just after a rebuild, which checkpoint()
// does (it rebuilds the running system's list, a physically neutral operation, then saves); from
// then on the running system and any system resumed from the file evolve identically. A sample
// written by save_sample() at another moment continues with the same forces and springs, but its
// grains are wrapped into the cell and its list rebuilt at other steps than in the saved run, so
// the two runs may part by rounding.
//
// A frozen list is restored as "frozen on the loaded contacts with F_N > 0"; that is the state of
// the saved run unless contacts frozen earlier have since opened (the engine does not expose the
// frozen key set).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "staircase/state/system.hpp"

namespace staircase::io {

// 2: energy line has relaxation_dissipation; 3: the contacts' plastic overlap (hp) and the
// associated_sliding line, without which a state of an associated path would load as another one.
inline constexpr int kSampleFormatVersion = 3;
inline constexpr int kOldestSampleFormatVersion = 2;  // read as h_p = 0, non-associated

template <int D>
std::string format_sample(const state::System<D>& system);
template <int D>
void save_sample(const std::filesystem::path& path, const state::System<D>& system);

// Rebuilds the neighbour list of a running system, then saves it (see above).
template <int D>
void checkpoint(const std::filesystem::path& path, state::System<D>& system);

// The dimension written in a sample file, to choose load_sample<2> or load_sample<3>.
int sample_dimension(const std::filesystem::path& path);

template <int D>
state::System<D> parse_sample(std::string_view text, const std::string& source);
template <int D>
state::System<D> load_sample(const std::filesystem::path& path);

// Makes a loaded system ready to step without re-evaluating its forces (see above).
template <int D>
void resume(state::System<D>& system);

// FNV-1a 64 of the bytes, the checksum of the last line.
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace staircase::io
