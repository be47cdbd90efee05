#include "staircase/io/vtk_writer.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "temp_folder.hpp"

using namespace staircase;

namespace {

// A minimal XML check: every tag closes in order, and the attributes of each tag are well quoted.
// Returns the first problem found, or an empty string.
std::string xml_problem(const std::string& text) {
  std::vector<std::string> open;
  std::size_t k = 0;
  if (text.rfind("<?xml", 0) != 0) return "no XML declaration";
  k = text.find("?>") + 2;
  while ((k = text.find('<', k)) != std::string::npos) {
    const std::size_t end = text.find('>', k);
    if (end == std::string::npos) return "unterminated tag";
    std::string tag = text.substr(k + 1, end - k - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return "unbalanced quotes in <" + tag + ">";
    if (tag.front() == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) return "</" + name + "> closes " + (open.empty() ? "nothing" : open.back());
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find(' ')));
    }
    k = end + 1;
  }
  return open.empty() ? "" : "<" + open.back() + "> never closed";
}

// The integer value of the first attribute called name.
long attribute(const std::string& text, const std::string& name) {
  const std::size_t at = text.find(" " + name + "=\"");
  if (at == std::string::npos) return -1;
  return std::stol(text.substr(at + name.size() + 3));
}

// Numbers inside the DataArray called name.
std::vector<double> data_array(const std::string& text, const std::string& name) {
  const std::size_t tag = text.find("Name=\"" + name + "\"");
  if (tag == std::string::npos) return {};
  const std::size_t start = text.find('>', tag) + 1;
  std::istringstream in(text.substr(start, text.find("</DataArray>", start) - start));
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Three disks in a periodic 10 x 10 cell: 0-1 touching inside, 0-2 touching across the x boundary.
state::System<2> three_disks() {
  state::System<2> s;
  s.cell.h = Mat<2>::Identity() * 10.0;
  s.cell.boundary.fill(geometry::AxisBoundary::periodic);
  s.particles.add(Vec<2>(0.4, 5.0), 0.5, 1.0);
  s.particles.add(Vec<2>(1.3, 5.0), 0.5, 1.0);
  s.particles.add(Vec<2>(9.5, 5.0), 0.5, 1.0);
  s.particles.w[0][1] = 0.25;
  s.pairs.i = {0, 0};
  s.pairs.j = {1, 2};
  s.pairs.image[0] = {0, -1};
  s.pairs.image[1] = {0, 0};
  s.pairs.history.resize(2);
  s.pairs.history.normal_force = {2.0, 3.0};
  s.pairs.history.tangential_force[1] = {0.5, -0.3};
  s.pairs.history.sliding = {0, 1};
  return s;
}

}  // namespace

TEST(VtkWriter, GrainsFileHasOnePointPerGrainAndItsData) {
  const auto s = three_disks();
  const std::vector<std::uint8_t> rattlers{0, 0, 1};
  const std::string text = io::format_grains_vtp(s, rattlers);
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_EQ(attribute(text, "NumberOfPoints"), 3);
  EXPECT_EQ(attribute(text, "NumberOfVerts"), 3);
  EXPECT_EQ(data_array(text, "radius"), std::vector<double>({0.5, 0.5, 0.5}));
  EXPECT_EQ(data_array(text, "Points"), std::vector<double>({0.4, 5, 0, 1.3, 5, 0, 9.5, 5, 0}));
  EXPECT_EQ(data_array(text, "spin")[5], 0.25);
  EXPECT_EQ(data_array(text, "id"), std::vector<double>({1, 2, 3}));
  EXPECT_EQ(data_array(text, "rattler"), std::vector<double>({0, 0, 1}));
}

TEST(VtkWriter, ContactLinesCrossPeriodicBoundariesFromIToIPlusBranch) {
  const std::string text = io::format_contacts_vtp(three_disks());
  EXPECT_EQ(xml_problem(text), "");
  EXPECT_EQ(attribute(text, "NumberOfPoints"), 4);
  EXPECT_EQ(attribute(text, "NumberOfLines"), 2);
  const auto p = data_array(text, "Points");
  ASSERT_EQ(p.size(), 12u);
  EXPECT_DOUBLE_EQ(p[9], 9.5 - 10.0);  // j = 2 drawn at its image next to grain 0
  EXPECT_EQ(data_array(text, "normal_force"), std::vector<double>({2, 3}));
  EXPECT_DOUBLE_EQ(data_array(text, "tangential_force")[1], 0.3);
  EXPECT_EQ(data_array(text, "sliding"), std::vector<double>({0, 1}));
}

TEST(VtkWriter, CellOutlineHasFourEdgesIn2DAndTwelveIn3D) {
  const std::string square = io::format_cell_vtp(three_disks());
  EXPECT_EQ(xml_problem(square), "");
  EXPECT_EQ(attribute(square, "NumberOfLines"), 4);
  state::System<3> s;
  s.cell.h(0, 1) = 0.3;
  const std::string box = io::format_cell_vtp(s);
  EXPECT_EQ(xml_problem(box), "");
  EXPECT_EQ(attribute(box, "NumberOfLines"), 12);
  EXPECT_EQ(attribute(box, "NumberOfPoints"), 24);
}

TEST(VtkWriter, SeriesWritesSnapshotsAndACollectionListingTheirTimes) {
  io::testing::TempFolder dir;
  io::VtkSeries series(dir / "vtk", "run");
  auto s = three_disks();
  series.add(0.0, s);
  s.particles.x[0][0] = 0.5;
  series.add(0.125, s);
  EXPECT_EQ(series.size(), 2u);
  for (const char* f : {"grains_0000.vtp", "contacts_0001.vtp", "cell_0001.vtp", "run.pvd"})
    EXPECT_TRUE(std::filesystem::exists(dir / "vtk" / f)) << f;
  const std::string pvd = slurp(series.collection_path());
  EXPECT_EQ(xml_problem(pvd), "");
  EXPECT_NE(pvd.find("timestep=\"0.125\" group=\"\" part=\"0\" file=\"grains_0001.vtp\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("file=\"contacts_0000.vtp\""), std::string::npos);
  const std::string grains = slurp(dir / "vtk" / "grains_0001.vtp");
  EXPECT_EQ(xml_problem(grains), "");
  EXPECT_EQ(data_array(grains, "Points")[0], 0.5);
}
