#include "staircase/io/lammps_data.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <numbers>

#include "staircase/core/errors.hpp"
#include "temp_folder.hpp"

using namespace staircase;

namespace {

const std::filesystem::path kDataDir = std::filesystem::path(STAIRCASE_SOURCE_DIR) / "tests" / "data";

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Asserts that parsing throws core::InputError whose message contains every fragment.
void expect_input_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    io::parse_lammps_data(text, "test.data");
    ADD_FAILURE() << "expected core::InputError for:\n" << text;
  } catch (const core::InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

const char* const kTwoAtoms =
    "title\n"
    "\n"
    "2 atoms\n"
    "1 atom types\n"
    "\n"
    "0 2 xlo xhi\n"
    "0 2 ylo yhi\n"
    "0 2 zlo zhi\n"
    "\n"
    "Atoms # sphere\n"
    "\n"
    "1 1 0.5 1000 0.5 0.5 0.5\n"
    "2 1 0.5 1000 1.5 0.5 0.5\n";

std::string with_line(int line, const std::string& replacement) {  // line counted from 1
  std::string text = kTwoAtoms;
  std::size_t start = 0;
  for (int k = 1; k < line; ++k) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  return text.replace(start, end - start, replacement);
}

io::LammpsData sample_data() {
  io::LammpsData d;
  d.atom_types = 2;
  d.box_lo = Vec<3>(-0.1, 0.3, 1.0 / 3.0);
  d.box_hi = Vec<3>(7.7, 8.9, 12.0);
  d.has_velocities = true;
  for (int k = 0; k < 5; ++k) {
    d.id.push_back(100 - 7 * k);
    d.type.push_back(1 + k % 2);
    d.diameter.push_back(0.1 * (k + 3) + 1e-17);
    d.density.push_back(2500.0 / 3.0 * (k + 1));
    d.position.push_back(Vec<3>(std::numbers::pi * k, -1.0 / (k + 1), 1e-300 * k));
    d.velocity.push_back(Vec<3>(1.0 / 7.0, -0.0, 2e-310));
    d.spin.push_back(Vec<3>(k, std::numbers::e, -1e300));
  }
  return d;
}

void expect_same(const io::LammpsData& a, const io::LammpsData& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.atom_types, b.atom_types);
  EXPECT_EQ(a.has_velocities, b.has_velocities);
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(same_bits(a.box_lo[d], b.box_lo[d]));
    EXPECT_TRUE(same_bits(a.box_hi[d], b.box_hi[d]));
  }
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_TRUE(same_bits(a.diameter[k], b.diameter[k])) << k;
    EXPECT_TRUE(same_bits(a.density[k], b.density[k])) << k;
    for (int d = 0; d < 3; ++d) {
      EXPECT_TRUE(same_bits(a.position[k][d], b.position[k][d])) << k << " " << d;
      EXPECT_TRUE(same_bits(a.velocity[k][d], b.velocity[k][d])) << k << " " << d;
      EXPECT_TRUE(same_bits(a.spin[k][d], b.spin[k][d])) << k << " " << d;
    }
  }
}

}  // namespace

TEST(LammpsData, TextRoundTripIsBitForBit) {
  const io::LammpsData d = sample_data();
  expect_same(d, io::parse_lammps_data(io::format_lammps_data(d), "round trip"));
}

TEST(LammpsData, FileRoundTripIsBitForBit) {
  io::testing::TempFolder dir;
  const io::LammpsData d = sample_data();
  io::write_lammps_data(dir / "x.data", d);
  expect_same(d, io::read_lammps_data(dir / "x.data"));
}

TEST(LammpsData, ReadsSmallFileWithImageFlagsCommentsMassesAndShuffledVelocities) {
  const io::LammpsData d = io::read_lammps_data(kDataDir / "beads20.data");
  ASSERT_EQ(d.size(), 20u);
  EXPECT_TRUE(d.has_velocities);
  EXPECT_EQ(d.box_lo, Vec<3>(-1.0, 0.5, 2.0));
  EXPECT_EQ(d.box_hi, Vec<3>(4.0, 5.5, 7.0));
  // First atom line: "18 1 0.5 2500 -0.5464349332806747 2.62259594571257 6.13426062336019 -1 0 -1".
  EXPECT_EQ(d.id[0], 18);
  EXPECT_EQ(d.diameter[0], 0.5);
  EXPECT_EQ(d.density[0], 2500.0);
  EXPECT_EQ(d.position[0][0], -0.5464349332806747 - 5.0);
  EXPECT_EQ(d.position[0][1], 2.62259594571257);
  EXPECT_EQ(d.position[0][2], 6.13426062336019 - 5.0);
  // Velocities are matched by id: "19 0.088706 0.66839 -0.878191 0.479844 0.795408 0.32495".
  const auto k19 = static_cast<std::size_t>(std::find(d.id.begin(), d.id.end(), 19) - d.id.begin());
  EXPECT_EQ(d.velocity[k19], Vec<3>(0.088706, 0.66839, -0.878191));
  EXPECT_EQ(d.spin[k19], Vec<3>(0.479844, 0.795408, 0.32495));
}

TEST(LammpsData, SmallFileBecomesAPeriodicSystemWithLoAtTheOrigin) {
  const io::LammpsData d = io::read_lammps_data(kDataDir / "beads20.data");
  const state::System<3> s = io::system_from_lammps<3>(d);
  ASSERT_EQ(s.particles.size(), 20u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(s.cell.periodic(a));
    EXPECT_EQ(s.cell.h(a, a), 5.0);
  }
  EXPECT_TRUE(s.cell.h.isDiagonal(0.0));
  EXPECT_EQ(s.cell.h_start, s.cell.h);
  EXPECT_EQ(s.particles.id[0], 18);
  EXPECT_EQ(s.particles.radius[0], 0.25);
  EXPECT_EQ(s.particles.x[0][0], -0.5464349332806747 - 5.0 - (-1.0));
  const double volume = std::numbers::pi * 0.5 * 0.5 * 0.5 / 6.0;
  EXPECT_DOUBLE_EQ(s.particles.mass[0], 2500.0 * volume);
}

TEST(LammpsData, TwoDimensionalSystemUsesDiskMassesPerUnitThickness) {
  const io::LammpsData d = io::read_lammps_data(kDataDir / "beads20.data");
  const state::System<2> s = io::system_from_lammps<2>(d);
  ASSERT_EQ(s.particles.size(), 20u);
  EXPECT_DOUBLE_EQ(s.particles.mass[0], 2500.0 * std::numbers::pi * 0.25 * 0.25);
  EXPECT_EQ(s.particles.w[0][0], d.spin[0][2]);
  EXPECT_EQ(s.cell.h(1, 1), 5.0);
}

TEST(LammpsData, SystemRoundTripKeepsGeometryBitForBit) {
  for (int dim : {2, 3}) {
    io::LammpsData d = sample_data();
    d.box_lo.setZero();
    auto check = [&](const auto& s) {
      const io::LammpsData written = io::lammps_from_system(s);
      const auto back = io::system_from_lammps<std::decay_t<decltype(s)>::dimension>(
          io::parse_lammps_data(io::format_lammps_data(written), "system round trip"));
      ASSERT_EQ(back.particles.size(), s.particles.size());
      EXPECT_EQ(back.cell.h, s.cell.h);
      for (std::size_t k = 0; k < s.particles.size(); ++k) {
        EXPECT_EQ(back.particles.id[k], s.particles.id[k]);
        EXPECT_TRUE(same_bits(back.particles.radius[k], s.particles.radius[k]));
        EXPECT_DOUBLE_EQ(back.particles.mass[k], s.particles.mass[k]);
        for (std::size_t a = 0; a < s.particles.x.size(); ++a) {
          EXPECT_TRUE(same_bits(back.particles.x[a][k], s.particles.x[a][k]));
          EXPECT_TRUE(same_bits(back.particles.v[a][k], s.particles.v[a][k]));
        }
        for (std::size_t a = 0; a < s.particles.w.size(); ++a)
          EXPECT_TRUE(same_bits(back.particles.w[a][k], s.particles.w[a][k]));
      }
    };
    if (dim == 2) {
      const auto s = io::system_from_lammps<2>(d);
      check(s);
      const io::LammpsData written = io::lammps_from_system(s);
      EXPECT_EQ(written.box_lo[2], -0.5);
      EXPECT_EQ(written.box_hi[2], 0.5);
      EXPECT_EQ(written.position[1][2], 0.0);
    } else {
      check(io::system_from_lammps<3>(d));
    }
  }
}

TEST(LammpsData, WritingASheared3DCellIsRefused) {
  state::System<3> s;
  s.cell.h(0, 1) = 0.1;
  EXPECT_THROW(io::lammps_from_system(s), std::invalid_argument);
}

TEST(LammpsData, ReferencePackingReadsAs4000Atoms) {
  // The benchmark's packing, kept in the repository.
  const std::filesystem::path path = std::filesystem::path(STAIRCASE_SOURCE_DIR) / "bench" / "data" / "pack3d_N4000.data";
  const io::LammpsData d = io::read_lammps_data(path);
  EXPECT_EQ(d.size(), 4000u);
  EXPECT_TRUE(d.has_velocities);
  const auto s = io::system_from_lammps<3>(d);
  EXPECT_EQ(s.particles.size(), 4000u);
  EXPECT_NEAR(s.cell.h(0, 0), 0.01702948808926109 - 0.00208278987118252, 1e-18);
}

TEST(LammpsData, ErrorsNameTheLineAndWhatWasExpected) {
  expect_input_error(with_line(12, "1 1 0.5 1000 0.5 0.5"), {"test.data:12:", "expected 7 or 10 columns", "found 6"});
  expect_input_error(with_line(12, "1 1 0.5 1000 0.5 abc 0.5"), {"test.data:12:", "y", "a number", "'abc'"});
  expect_input_error(with_line(12, "1 1 -0.5 1000 0.5 0.5 0.5"), {"test.data:12:", "diameter", "positive"});
  expect_input_error(with_line(12, "1 1 0 1000 0.5 0.5 0.5"), {"test.data:12:", "diameter", "positive"});
  expect_input_error(with_line(12, "1 1 0.5 1000 nan 0.5 0.5"), {"test.data:12:", "x", "finite", "'nan'"});
  expect_input_error(with_line(12, "1 2 0.5 1000 0.5 0.5 0.5"), {"test.data:12:", "atom type", "[1, 1]"});
  expect_input_error(with_line(13, "1 1 0.5 1000 1.5 0.5 0.5"), {"test.data:13:", "atom id 1 appears twice", "line 12"});
  expect_input_error(with_line(12, "1 1 0.5 1000 0.5 0.5 0.5 0 1"), {"test.data:12:", "7 or 10 columns"});
  expect_input_error(with_line(12, "1 1 0.5 1000 0.5 0.5 0.5 0 1.5 0"), {"test.data:12:", "image flag iy", "integer"});
  expect_input_error(with_line(3, "3 atoms"), {"test.data:", "ends after 2 of the 3 lines of the Atoms section"});
  expect_input_error(with_line(3, "1 atoms"), {"test.data:13:", "more lines than the header"});
  expect_input_error(with_line(3, "two atoms"), {"test.data:3:", "unrecognised header line"});
  expect_input_error(with_line(6, "2 0 xlo xhi"), {"test.data:6:", "xlo < xhi"});
  expect_input_error(with_line(9, "0.1 0 0 xy xz yz"), {"test.data:9:", "triclinic", "expected 0 0 0"});
  expect_input_error(with_line(10, "Atoms # atomic"), {"test.data:10:", "style 'atomic'", "sphere"});
  expect_input_error(with_line(10, "Bonds"), {"test.data:10:", "unsupported section 'Bonds'"});
  expect_input_error(with_line(4, ""), {"no 'K atom types' line"});
  expect_input_error(with_line(3, ""), {"no 'N atoms' line"});
  expect_input_error(with_line(9, "3 bonds"), {"test.data:9:", "'bonds' must be 0"});
  expect_input_error(std::string(kTwoAtoms) + "\nVelocities\n\n1 0 0 0 0 0 0\n1 0 0 0 0 0 0\n",
                     {"test.data:18:", "velocity of atom id 1 given twice"});
  expect_input_error(std::string(kTwoAtoms) + "\nVelocities\n\n1 0 0 0 0 0 0\n3 0 0 0 0 0 0\n",
                     {"test.data:18:", "atom id 3", "does not list"});
  expect_input_error(std::string(kTwoAtoms) + "\nVelocities\n\n1 0 0 0 0 0\n", {"test.data:17:", "7 columns"});
  expect_input_error("", {"empty file"});
}

TEST(LammpsData, MissingFileIsAnInputErrorNamingThePath) {
  try {
    io::read_lammps_data("/nonexistent/folder/x.data");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/x.data"), std::string::npos);
  }
}
