// Bad sample files through `staircase run` with [sample] from = <file>: malformed LAMMPS data files
// and staircase samples whose state is inconsistent (grains beyond a wall, a corrupted checksum,
// NaN positions, a cell with a non-positive edge). Each exits 2 before any work, names the line or
// the grain and what was expected, and writes nothing.
#include <cmath>
#include <limits>

#include "cli_harness.hpp"
#include "staircase/experiment/system_builder.hpp"
#include "staircase/io/config.hpp"
#include "staircase/io/sample_file.hpp"

namespace staircase::cli::testing {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

// Line index (0-based) of the k-th line after "Atoms # sphere" that holds data.
std::size_t atom_line(const std::vector<std::string>& lines, std::size_t k) {
  std::size_t i = 0;
  while (lines[i].rfind("Atoms", 0) != 0) ++i;
  for (++i;; ++i)
    if (!lines[i].empty() && k-- == 0) return i;
}

class CliSampleErrors : public CliTest {
 protected:
  // An experiment that measures the grains of `file`.
  CliResult measure(const std::string& file, std::vector<std::string> sets = {}) const {
    write_text(*this / "e.toml", "[sample]\nfrom = \"" + file + "\"\n\n[test]\nkind = \"measure\"\n");
    return run("e.toml", std::move(sets));
  }
  // beads20.data with its lines edited by f; returns the file name.
  template <class F>
  std::string edited_beads(F&& f) const {
    std::vector<std::string> lines = lines_of(read_text(kBeads20));
    f(lines);
    write_text(*this / "beads.data", joined(lines));
    return "beads.data";
  }
  // A small valid 2D walled sample (the generated gas), to be damaged by the test.
  static state::System<2> walled_sample() {
    const io::Config c = io::Config::parse("", "<test>", {"sample.dim=2", "sample.n=20", "sample.boundary=\"walls\""});
    return experiment::build_system<2>(c);
  }
};

TEST_F(CliSampleErrors, ValidBeadsAreMeasured) {
  const CliResult r = measure(edited_beads([](auto&) {}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(summary()["n"], 20);
  EXPECT_EQ(summary()["dim"], 3);
}

TEST_F(CliSampleErrors, AtomsLineWithMissingColumns) {
  std::size_t line = 0;
  const auto file = edited_beads([&](auto& lines) {
    line = atom_line(lines, 4);
    lines[line] = "8 1 0.54 2500 2.4019998659089294 2.6379615283470144";
  });
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(line + 1) + ":",
                   "expected 7 or 10 columns", "found 6");
}

TEST_F(CliSampleErrors, NegativeDiameter) {
  std::size_t line = 0;
  const auto file = edited_beads([&](auto& lines) {
    line = atom_line(lines, 7);
    lines[line] = "4 1 -0.57 2500 -0.1751894817821339 2.2102790307992892 6.666351060903188 1 -1 -1";
  });
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(line + 1) + ":", "diameter",
                   "a positive number", "-0.57");
}

TEST_F(CliSampleErrors, NanCoordinate) {
  std::size_t line = 0;
  const auto file = edited_beads([&](auto& lines) {
    line = atom_line(lines, 0);
    lines[line] = "18 1 0.5 2500 -0.5464349332806747 nan 6.13426062336019 -1 0 -1";
  });
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(line + 1) + ":", "y",
                   "a finite number", "'nan'");
}

TEST_F(CliSampleErrors, NanCoordinateEvenWithDimensionGiven) {
  // With sample.dim set, the file is not read to detect the dimension: the loader must still reject it.
  std::size_t line = 0;
  const auto file = edited_beads([&](auto& lines) {
    line = atom_line(lines, 2);
    lines[line] = "12 1 0.52 2500 1.095695217857326 3.2034294276607125 NaN 0 -1 0";
  });
  EXPECT_BAD_INPUT(measure(file, {"sample.dim=3"}), *this / "out", "beads.data:" + std::to_string(line + 1) + ":",
                   "finite");
}

TEST_F(CliSampleErrors, MoreAtomsInHeaderThanLines) {
  const auto file = edited_beads([](auto& lines) {
    for (auto& l : lines)
      if (l == "20 atoms") l = "21 atoms";
  });
  const auto lines = lines_of(read_text(*this / file));
  std::size_t velocities = 0;
  while (lines[velocities] != "Velocities") ++velocities;
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(velocities + 1) + ":",
                   "section Atoms has 20 lines, expected 21");
}

TEST_F(CliSampleErrors, FewerAtomsInHeaderThanLines) {
  std::size_t extra = 0;
  const auto file = edited_beads([&](auto& lines) {
    for (auto& l : lines)
      if (l == "20 atoms") l = "19 atoms";
    extra = atom_line(lines, 19);
  });
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(extra + 1) + ":",
                   "unexpected data line");
}

TEST_F(CliSampleErrors, DuplicateAtomId) {
  std::size_t line = 0;
  const auto file = edited_beads([&](auto& lines) {
    line = atom_line(lines, 1);
    lines[line].replace(0, 2, "18");  // the id of the first atom
  });
  EXPECT_BAD_INPUT(measure(file), *this / "out", "beads.data:" + std::to_string(line + 1) + ":",
                   "atom id 18 appears twice");
}

TEST_F(CliSampleErrors, PeriodicCellNarrowerThanTwoCutoffs) {
  write_text(*this / "small.data",
             "two big beads in a small periodic box\n\n2 atoms\n1 atom types\n\n0 1.5 xlo xhi\n0 1.5 ylo yhi\n"
             "0 1.5 zlo zhi\n\nAtoms # sphere\n\n1 1 1.0 2500 0.4 0.4 0.4\n2 1 1.0 2500 1.1 1.1 1.1\n");
  EXPECT_BAD_INPUT(measure("small.data"), *this / "out", "small.data", "periodic cell", "along axis x",
                   "twice the neighbour cutoff");
}

TEST_F(CliSampleErrors, WalledSampleIsMeasured) {
  io::save_sample(*this / "ok.sample", walled_sample());
  const CliResult r = measure("ok.sample");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(summary()["n"], 20);
}

TEST_F(CliSampleErrors, GrainOverlappingAWallByLessThanItsRadiusIsAccepted) {
  auto s = walled_sample();
  s.particles.x[0][3] = 0.6 * s.particles.radius[3];  // overlap 0.4 r with the wall x = 0
  io::save_sample(*this / "touch.sample", s);
  const CliResult r = measure("touch.sample");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(CliSampleErrors, GrainBeyondTheLowerWall) {
  auto s = walled_sample();
  s.particles.x[0][3] = -0.1 * s.particles.radius[3];  // overlap 1.1 r: centre beyond the wall
  io::save_sample(*this / "beyond.sample", s);
  EXPECT_BAD_INPUT(measure("beyond.sample"), *this / "out", "beyond.sample",
                   "grain id " + std::to_string(s.particles.id[3]), "outside the walls", "x = 0",
                   "strictly between them");
}

TEST_F(CliSampleErrors, GrainBeyondTheUpperWall) {
  auto s = walled_sample();
  s.particles.x[1][5] = s.cell.h(1, 1) + 0.2;
  io::save_sample(*this / "beyond.sample", s);
  EXPECT_BAD_INPUT(measure("beyond.sample"), *this / "out", "beyond.sample", "outside the walls", "y = ");
}

TEST_F(CliSampleErrors, WallsCloserThanAGrain) {
  auto s = walled_sample();
  const double d = 2.0 * s.particles.largest_radius();
  s.cell.h(1, 1) = 0.9 * d;
  s.cell.h_start = s.cell.h;
  for (std::size_t k = 0; k < s.particles.size(); ++k) s.particles.x[1][k] = 0.45 * d;
  io::save_sample(*this / "narrow.sample", s);
  EXPECT_BAD_INPUT(measure("narrow.sample"), *this / "out", "narrow.sample", "walls along axis y",
                   "opposite walls would overlap");
}

TEST_F(CliSampleErrors, WalledCellWithNonPositiveEdge) {
  auto s = walled_sample();
  s.cell.h(0, 0) = -s.cell.h(0, 0);
  io::save_sample(*this / "flipped.sample", s);
  EXPECT_BAD_INPUT(measure("flipped.sample"), *this / "out", "flipped.sample",
                   "edge length along axis 0 must be positive");
}

TEST_F(CliSampleErrors, NanPositionInSample) {
  auto s = walled_sample();
  s.particles.x[1][7] = std::numeric_limits<double>::quiet_NaN();
  io::save_sample(*this / "nan.sample", s);  // a valid checksum over a NaN
  const auto lines = lines_of(read_text(*this / "nan.sample"));
  std::size_t header = 0;
  while (lines[header].rfind("particles ", 0) != 0) ++header;
  const std::size_t line = header + 1 + 7 + 1;  // 1-based line of grain row 7
  EXPECT_BAD_INPUT(measure("nan.sample"), *this / "out", "nan.sample:" + std::to_string(line) + ":", "y",
                   "a finite number");
}

TEST_F(CliSampleErrors, CorruptedChecksum) {
  io::save_sample(*this / "bad.sample", walled_sample());
  std::string text = read_text(*this / "bad.sample");
  const std::size_t at = text.find("particles ");
  const std::size_t row = text.find('\n', at) + 1;  // first grain row
  const std::size_t digit = text.find("0x1.", row) + 4;
  text[digit] = text[digit] == '0' ? '1' : '0';  // one changed digit of a radius
  write_text(*this / "bad.sample", text);
  const std::size_t last = lines_of(text).size();
  EXPECT_BAD_INPUT(measure("bad.sample"), *this / "out", "bad.sample:" + std::to_string(last) + ":",
                   "checksum mismatch", "modified or corrupted");
  // Also when the dimension is given (the file is then only read by the loader).
  EXPECT_BAD_INPUT(measure("bad.sample", {"sample.dim=2"}), *this / "out", "checksum mismatch");
}

TEST_F(CliSampleErrors, TruncatedSample) {
  io::save_sample(*this / "cut.sample", walled_sample());
  std::string text = read_text(*this / "cut.sample");
  text.resize(text.size() / 2);
  write_text(*this / "cut.sample", text);
  EXPECT_BAD_INPUT(measure("cut.sample"), *this / "out", "cut.sample:", "truncated");
}

TEST_F(CliSampleErrors, SampleOfTheWrongDimension) {
  io::save_sample(*this / "flat.sample", walled_sample());
  EXPECT_BAD_INPUT(measure("flat.sample", {"sample.dim=3"}), *this / "out", "flat.sample", "2D sample",
                   "experiment is 3D");
}

}  // namespace
}  // namespace staircase::cli::testing
