#include "staircase/io/sample_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "staircase/dynamics/integrator.hpp"
#include "staircase/core/errors.hpp"
#include "staircase/io/system_validation.hpp"
#include "temp_folder.hpp"

using namespace staircase;

namespace {

constexpr std::uint64_t kSeed = 20240611;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

// Grains on a lattice with random radii and velocities: a dense gas in which contacts form and slide.
template <int D>
state::System<D> lattice_gas(std::array<int, D> cells, double spacing, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  state::System<D> s;
  Mat<D> h = Mat<D>::Zero();
  for (int a = 0; a < D; ++a) h(a, a) = cells[a] * spacing;
  s.cell.h = h;
  s.cell.h_start = h;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  std::array<int, D> index{};
  while (true) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = (index[a] + 0.5) * spacing;
    const std::size_t k = s.particles.add(x, spacing * (0.45 + 0.05 * unit(rng)), 1.0);
    Vec<D> v;
    for (int a = 0; a < D; ++a) v[a] = unit(rng);
    s.particles.set_velocity(k, v);
    int a = 0;
    while (a < D && ++index[a] == cells[a]) index[a++] = 0;
    if (a == D) break;
  }
  s.neighbors.skin = 0.2 * spacing;
  return s;
}

state::System<2> periodic_disks() {
  auto s = lattice_gas<2>({10, 5}, 1.0, kSeed);
  s.contact.elastic = contact::LinearSpring{1e4, 5e3};
  s.contact.friction_coefficient = 0.5;
  s.contact.damping_ratio = 0.05;
  s.cell.driver[0].strain_rate = 1e-2;
  s.cell.h_dot(0, 1) = 0.02;  // steady shear, kept by the integrator
  s.time_step = dynamics::shortest_contact_period(s, 0.0) / 50.0;
  return s;
}

state::System<2> disks_between_walls() {
  auto s = lattice_gas<2>({8, 6}, 1.0, kSeed + 1);
  s.cell.boundary[1] = geometry::AxisBoundary::walls;
  s.cell.driver[1].control = geometry::AxisControl::stress;
  s.cell.driver[1].target_stress = 50.0;
  s.cell.driver[1].mass = 5.0;
  s.cell.driver[1].damping = 20.0;
  s.contact.elastic = contact::LinearSpring{1e4, 5e3};
  s.contact.friction_coefficient = 0.4;
  s.contact.wall_friction_coefficient = 0.3;
  s.contact.damping_ratio = 0.1;
  s.time_step = dynamics::shortest_contact_period(s, 0.0) / 50.0;
  return s;
}

state::System<3> periodic_beads() {
  auto s = lattice_gas<3>({4, 4, 4}, 1.1, kSeed + 2);
  s.contact.elastic = contact::HertzMindlin{1e5, 0.3};
  s.contact.friction_coefficient = 0.3;
  s.contact.damping_ratio = 0.05;
  s.cell.driver[0].control = geometry::AxisControl::stress;
  s.cell.driver[0].target_stress = 1.0;
  s.cell.driver[0].mass = 10.0;
  s.cell.driver[0].damping = 10.0;
  s.cell.driver[2].strain_rate = 1e-2;
  s.time_step = dynamics::shortest_contact_period(s, 0.01) / 50.0;
  return s;
}

template <int D>
std::size_t loaded_springs(const state::System<D>& s) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < s.pairs.size(); ++c)
    if (s.pairs.history.normal_force[c] > 0.0 && s.pairs.history.tangential(c).squaredNorm() > 0.0) ++n;
  return n;
}

// Runs until some contacts carry tangential springs, checkpoints, resumes a copy from the file and
// steps both: they must stay bit-identical.
template <int D>
void expect_bit_identical_continuation(state::System<D> original) {
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  io::testing::TempFolder dir;
  dynamics::prepare(original);
  int k = 0;
  for (; k < 5000 && (k < 300 || loaded_springs(original) < 3); ++k) dynamics::step(original);
  ASSERT_GE(loaded_springs(original), 3u) << "the gas formed no frictional contacts";

  io::checkpoint(dir / "mid.sample", original);
  state::System<D> copy = io::load_sample<D>(dir / "mid.sample");
  io::resume(copy);
  EXPECT_EQ(io::format_sample(copy), io::format_sample(original));
  EXPECT_EQ(loaded_springs(copy), loaded_springs(original));

  const auto builds_before = copy.neighbors.builds();
  for (int n = 0; n < 200; ++n) {
    dynamics::step(original);
    dynamics::step(copy);
  }
  EXPECT_GT(copy.neighbors.builds(), builds_before) << "no neighbour rebuild happened after the restart";
  for (int a = 0; a < D; ++a) {
    EXPECT_TRUE(same_bits(copy.particles.x[a], original.particles.x[a])) << "axis " << a;
    EXPECT_TRUE(same_bits(copy.particles.v[a], original.particles.v[a])) << "axis " << a;
  }
  for (int a = 0; a < kRotationDofs<D>; ++a) EXPECT_TRUE(same_bits(copy.particles.w[a], original.particles.w[a]));
  EXPECT_EQ(io::format_sample(copy), io::format_sample(original));  // every saved field, bit for bit
}

// The text without its checksum line, and the same text sealed again with a fresh checksum.
std::string body_of(const std::string& text) { return text.substr(0, text.rfind("checksum fnv1a64 ")); }
std::string seal(const std::string& body) { return body + fmt::format("checksum fnv1a64 {:016x}\n", io::fnv1a64(body)); }

std::size_t line_of(const std::string& text, std::size_t offset) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

void expect_input_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    io::parse_sample<2>(text, "x.sample");
    ADD_FAILURE() << "expected core::InputError";
  } catch (const core::InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

state::System<2> stepped_disks() {
  auto s = periodic_disks();
  dynamics::prepare(s);
  for (int k = 0; k < 300; ++k) dynamics::step(s);
  return s;
}

}  // namespace

TEST(SampleFile, PeriodicFrictionalDisksContinueBitForBitAfterCheckpoint) {
  expect_bit_identical_continuation(periodic_disks());
}

TEST(SampleFile, DisksBetweenStressDrivenWallsContinueBitForBit) {
  auto s = disks_between_walls();
  expect_bit_identical_continuation(std::move(s));
}

TEST(SampleFile, HertzBeadsUnderMixedControlContinueBitForBit) { expect_bit_identical_continuation(periodic_beads()); }

// Associated sliding: the contacts' dilation (h_p) is state, saved and read back with the rule.
TEST(SampleFile, DilatedBeadsUnderAssociatedSlidingContinueBitForBit) {
  auto s = periodic_beads();
  s.contact.associated_sliding = true;
  auto probe = s;  // the gas does slide, and dilates, within the continuation's steps
  dynamics::prepare(probe);
  std::size_t dilated = 0;
  for (int k = 0; k < 1000 && dilated < 3; ++k) {
    dynamics::step(probe);
    dilated = static_cast<std::size_t>(std::count_if(probe.pairs.history.plastic_overlap.begin(),
                                                     probe.pairs.history.plastic_overlap.end(),
                                                     [](double h) { return h < 0.0; }));
  }
  ASSERT_GE(dilated, 3u);
  expect_bit_identical_continuation(s);
}

TEST(SampleFile, WallContactsAreSavedWithTheirSprings) {
  auto s = disks_between_walls();
  dynamics::prepare(s);
  for (int k = 0; k < 2000; ++k) dynamics::step(s);
  ASSERT_GT(s.wall_contacts.size(), 0u);
  const auto back = io::parse_sample<2>(io::format_sample(s), "walls");
  EXPECT_EQ(back.wall_contacts.particle, s.wall_contacts.particle);
  EXPECT_EQ(back.wall_contacts.wall, s.wall_contacts.wall);
  EXPECT_TRUE(same_bits(back.wall_contacts.history.tangential_force[0], s.wall_contacts.history.tangential_force[0]));
  EXPECT_TRUE(same_bits(back.wall_contacts.history.normal_force, s.wall_contacts.history.normal_force));
}

TEST(SampleFile, PrepareAfterLoadKeepsTheSprings) {
  auto s = stepped_disks();
  const std::size_t springs = loaded_springs(s);
  ASSERT_GT(springs, 0u);
  auto copy = io::parse_sample<2>(io::format_sample(s), "springs");
  dynamics::prepare(copy);  // re-evaluates the forces: springs carried by (i, j), advanced by one increment
  EXPECT_EQ(loaded_springs(copy), springs);
}

TEST(SampleFile, EveryDoubleRoundTripsExactly) {
  auto s = stepped_disks();
  s.time = 5e-324;  // smallest subnormal
  s.energy.boundary_work = -0.0;
  s.energy.damping_dissipation = std::numeric_limits<double>::max();
  s.energy.friction_dissipation = 1.0 / 3.0;
  s.cell.h_start(0, 1) = -std::numeric_limits<double>::min();
  const auto back = io::parse_sample<2>(io::format_sample(s), "exact");
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.time), std::bit_cast<std::uint64_t>(s.time));
  EXPECT_TRUE(std::signbit(back.energy.boundary_work));
  EXPECT_EQ(back.energy.damping_dissipation, s.energy.damping_dissipation);
  EXPECT_EQ(back.energy.friction_dissipation, s.energy.friction_dissipation);
  EXPECT_EQ(back.cell.h_start, s.cell.h_start);
  EXPECT_EQ(io::format_sample(back), io::format_sample(s));
}

TEST(SampleFile, SampleDimensionReadsTheHeader) {
  io::testing::TempFolder dir;
  io::save_sample(dir / "a.sample", stepped_disks());
  io::save_sample(dir / "b.sample", periodic_beads());
  EXPECT_EQ(io::sample_dimension(dir / "a.sample"), 2);
  EXPECT_EQ(io::sample_dimension(dir / "b.sample"), 3);
  try {
    io::load_sample<3>(dir / "a.sample");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.sample:2: dimension 2: expected 3"), std::string::npos) << e.what();
  }
}

TEST(SampleFile, FlippedByteIsDetectedByTheChecksum) {
  const std::string text = io::format_sample(stepped_disks());
  const std::size_t lines = line_of(text, text.size() - 1);
  for (std::size_t at : {text.size() / 3, text.size() / 2, text.size() - 40}) {
    std::string bad = text;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    if (bad[at] == '\n' || text[at] == '\n') continue;
    if (at >= text.rfind("checksum")) {
      expect_input_error(bad, {"x.sample:" + std::to_string(lines) + ":", "checksum"});
    } else {
      expect_input_error(bad, {"x.sample:" + std::to_string(lines) + ":", "checksum mismatch", "corrupted"});
    }
  }
}

TEST(SampleFile, TruncationIsDetected) {
  const std::string text = io::format_sample(stepped_disks());
  expect_input_error(text.substr(0, text.size() / 2), {"truncated"});
  expect_input_error(text.substr(0, text.size() - 1), {"truncated"});
  expect_input_error(body_of(text), {"truncated", "checksum fnv1a64"});
  expect_input_error("", {"empty file"});
}

// A version 2 file (no hp column, no associated_sliding line) reads as the same state with h_p = 0
// under the non-associated rule.
TEST(SampleFile, Version2FilesReadWithoutDilation) {
  const std::string text = io::format_sample(stepped_disks());
  std::istringstream in(body_of(text));
  std::string v2, line;
  bool history_rows = false;
  while (std::getline(in, line)) {
    if (line.rfind("staircase-sample 3", 0) == 0) line = "staircase-sample 2";
    if (line == "associated_sliding 0") continue;
    if (line.rfind("pairs ", 0) == 0 || line.rfind("wall_contacts ", 0) == 0) {
      line.replace(line.find(" hp "), 3, "");
      history_rows = true;
    } else if (history_rows) {  // the hp field is the one before the last
      const std::size_t last = line.rfind(' ');
      const std::size_t hp = line.rfind(' ', last - 1);
      ASSERT_EQ(line.substr(hp + 1, last - hp - 1), "0x0p+0") << line;
      line.erase(hp, last - hp);
    }
    v2 += line + "\n";
  }
  const auto back = io::parse_sample<2>(seal(v2), "v2");
  EXPECT_FALSE(back.contact.associated_sliding);
  EXPECT_EQ(io::format_sample(back), text);
}

TEST(SampleFile, OtherVersionsAndFilesAreRefusedByName) {
  const std::string text = io::format_sample(stepped_disks());
  std::string v1 = body_of(text);
  v1.replace(0, std::string("staircase-sample 3").size(), "staircase-sample 1");
  expect_input_error(seal(v1), {"x.sample:1:", "format version 1: expected 3", "versions 2 to 3"});
  std::string v4 = body_of(text);
  v4.replace(0, std::string("staircase-sample 3").size(), "staircase-sample 4");
  expect_input_error(seal(v4), {"x.sample:1:", "format version 4"});
  expect_input_error("LAMMPS data file\n\n2 atoms\n", {"x.sample:1:", "not a staircase sample"});
}

TEST(SampleFile, BadValuesUnderAValidChecksumNameTheirLine) {
  const std::string body = body_of(io::format_sample(stepped_disks()));
  const std::size_t particles = body.find("\nparticles ") + 1;
  const std::size_t row = body.find('\n', particles) + 1;  // first particle row: "<id> <radius> ..."
  const std::size_t radius = body.find(' ', row) + 1;
  const std::size_t radius_end = body.find(' ', radius);
  const std::string line = std::to_string(line_of(body, row));

  std::string bad = body;
  bad.replace(radius, radius_end - radius, "abc");
  expect_input_error(seal(bad), {"x.sample:" + line + ":", "radius: expected a number, found 'abc'"});
  bad = body;
  bad.replace(radius, radius_end - radius, "-0x1p-1");
  expect_input_error(seal(bad), {"x.sample:" + line + ":", "radius: expected a positive length"});
  bad = body;
  bad.replace(radius, radius_end - radius, "nan");
  expect_input_error(seal(bad), {"x.sample:" + line + ":", "radius: expected a finite number"});

  std::string walled = body_of(io::format_sample(disks_between_walls()));
  walled.replace(walled.find("\nassociated_sliding 0\n"), 22, "\nassociated_sliding 1\n");
  expect_input_error(seal(walled), {"x.sample:", "associated_sliding 1 in a cell with walls"});

  bad = body;
  const std::size_t friction = bad.find("\nfriction ") + 1;
  bad.replace(friction, bad.find('\n', friction) - friction, "friction -0x1p+0");
  expect_input_error(seal(bad), {"x.sample:", "contact.friction must be >= 0"});

  bad = body;
  const std::size_t pairs = bad.find("\npairs ") + 1;
  const std::size_t first_pair = bad.find('\n', pairs) + 1;
  bad.erase(first_pair, bad.find('\n', first_pair) + 1 - first_pair);
  expect_input_error(seal(bad), {"x.sample:", "section 'pairs' ends after", "(the counts line); found 'wall_contacts'"});

  bad = body;
  const std::size_t counts = bad.find("counts particles ");
  bad.replace(counts, bad.find('\n', counts) - counts, "counts particles 50 pairs -1 wall_contacts 0");
  expect_input_error(seal(bad), {"x.sample:3:", "pair count: expected an integer in [0, 4294967295], found '-1'"});
}

// A sample file whose ids repeat is read (its checksum may well match) but refused before use: ids
// name the grains in every message and output. The message names the id and both rows.
TEST(SampleFile, RepeatedGrainIdIsRefusedNamingBothRows) {
  auto s = lattice_gas<2>({3, 3}, 1.2, kSeed);
  s.contact.elastic = contact::LinearSpring{1e3, 500.0};
  s.particles.id[7] = s.particles.id[2];
  const auto back = io::parse_sample<2>(io::format_sample(s), "ids.sample");
  try {
    io::validate_system(back, "ids.sample");
    FAIL() << "a repeated id was accepted";
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fmt::format("grain id {} appears twice (rows 3 and 8)", s.particles.id[2])), std::string::npos)
        << what;
  }
}
