// Happy paths of the staircase binary: keys, a tiny measured run and its outputs, a rerun from
// config.resolved.toml, the example on the 4000-bead packing, bench dem, a .sample round trip
// and a LAMMPS data round trip (output.lammps_data).
#include <regex>

#include "cli_harness.hpp"

namespace staircase::cli::testing {
namespace {

using CliRun = CliTest;

// The lines of a resolved config without their comments.
std::string values_of(const std::string& toml) {
  std::istringstream in(toml);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find("  #");
    if (line.rfind("#", 0) == 0) continue;
    out += (hash == std::string::npos ? line : line.substr(0, hash)) + "\n";
  }
  return out;
}

// Two runs of the same 3D state give the same grains, solid fraction, coordination and pressure.
void expect_same_3d_state(const nlohmann::json& a, const nlohmann::json& b) {
  EXPECT_EQ(b["dim"], 3);
  EXPECT_EQ(a["n"], b["n"]);
  EXPECT_EQ(a["phi"].get<double>(), b["phi"].get<double>());
  EXPECT_EQ(a["z"].get<double>(), b["z"].get<double>());
  EXPECT_NEAR(a["pressure"].get<double>(), b["pressure"].get<double>(), 1e-9 * a["pressure"].get<double>());
}

// A LAMMPS data file with the fourth column (density) of its Atoms lines blanked.
std::string without_density(const std::string& data) {
  std::istringstream in(data);
  std::string out;
  bool atoms = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Atoms", 0) == 0) atoms = true;
    else if (line.rfind("Velocities", 0) == 0) atoms = false;
    else if (atoms && !line.empty()) {
      std::istringstream fields(line);
      std::vector<std::string> f;
      for (std::string w; fields >> w;) f.push_back(w);
      if (f.size() > 3) f[3] = "-";
      line.clear();
      for (const auto& w : f) line += w + " ";
    }
    out += line + "\n";
  }
  return out;
}

TEST_F(CliRun, KeysListsEveryKey) {
  const CliResult r = cli({"keys"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("sample.n "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("contact.friction"), std::string::npos);
  EXPECT_NE(r.out.find("test.kind"), std::string::npos);
  const CliResult md = cli({"keys", "--markdown"});
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("| `sample.n` |"), std::string::npos) << md.out;
}

TEST_F(CliRun, MeasureWritesSummaryResolvedConfigAndVtk) {
  const CliResult r = run("", {"test.kind=measure", "sample.n=30"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("complete"), std::string::npos) << r.out;
  const auto j = summary();
  for (const char* key : {"dim", "n", "phi", "z", "z_star", "rattler_fraction", "pressure", "stress", "kappa", "steps",
                          "wall_seconds"})
    EXPECT_TRUE(j.contains(key)) << key << " missing from " << j.dump();
  EXPECT_EQ(j["dim"], 2);
  EXPECT_EQ(j["n"], 30);
  ASSERT_TRUE(j["stress"].is_array());
  EXPECT_EQ(j["stress"].size(), 4u);
  EXPECT_GT(j["phi"].get<double>(), 0.0);
  EXPECT_LT(j["phi"].get<double>(), 1.0);
  EXPECT_GT(j["kappa"].get<double>(), 0.0);
  EXPECT_GE(j["wall_seconds"].get<double>(), 0.0);
  EXPECT_EQ(j["steps"], 0);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(*this / "out/config.resolved.toml"));
  EXPECT_TRUE(std::filesystem::exists(*this / "out/vtk/snapshots.pvd"));
  EXPECT_FALSE(std::filesystem::exists(*this / "out/curve.csv"));  // measure records no curve
}

TEST_F(CliRun, ResolvedConfigRunsAgainToTheSameState) {
  ASSERT_EQ(run("", {"test.kind=measure", "sample.n=30", "sample.seed=7"}).code, 0);
  const std::string resolved = read_text(*this / "out/config.resolved.toml");
  EXPECT_NE(resolved.find("n = 30"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("kind = \"measure\""), std::string::npos) << resolved;
  const CliResult again = run("out/config.resolved.toml", {}, "again");
  ASSERT_EQ(again.code, 0) << again.err;
  const auto a = summary("out");
  const auto b = summary("again");
  EXPECT_EQ(a["n"], b["n"]);
  EXPECT_EQ(a["phi"].get<double>(), b["phi"].get<double>());
  EXPECT_EQ(a["z"].get<double>(), b["z"].get<double>());
  EXPECT_EQ(a["pressure"].get<double>(), b["pressure"].get<double>());
  // The second resolved config holds the same values (only the "(default)" remarks differ: every key
  // is explicit the second time).
  EXPECT_EQ(values_of(read_text(*this / "again/config.resolved.toml")), values_of(resolved));
}

TEST_F(CliRun, ShortRunWritesACurve) {
  const CliResult r = run("", {"test.kind=run", "sample.n=20", "test.steps=20", "test.check_interval=10",
                               "output.vtk=false", "output.save_sample=false"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(summary()["steps"], 20);
  const std::string curve = read_text(*this / "out/curve.csv");
  EXPECT_EQ(std::count(curve.begin(), curve.end(), '\n'), 4) << curve;  // header, steps 0, 10, 20
  EXPECT_FALSE(std::filesystem::exists(*this / "out/vtk"));
  EXPECT_FALSE(std::filesystem::exists(*this / "out/final.sample"));
}

TEST_F(CliRun, CompressionOutOfStepsExitsThreeWithASummary) {
  // test.kind left at its default (compress): the run looks the kind up again after other keys.
  write_text(*this / "c.toml", "[sample]\nn = 20\n\n[test]\nmax_steps = 10\ncheck_interval = 5\n");
  const CliResult r = run("c.toml", {"output.vtk=false"});
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.out.find("incomplete"), std::string::npos) << r.out;
  const auto j = summary();
  EXPECT_EQ(j["test"], "compress");
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_NE(j["reason"].get<std::string>().find("budget"), std::string::npos) << j["reason"];
  EXPECT_EQ(j["steps"], 10);
  const std::string curve = read_text(*this / "out/curve.csv");
  EXPECT_EQ(curve.rfind("time,steps,", 0), 0u) << curve;
  EXPECT_GE(std::count(curve.begin(), curve.end(), '\n'), 3) << curve;
}

TEST_F(CliRun, ExampleMeasuresThe4000BeadPacking) {
  const CliResult r = run((kSourceDir / "examples" / "measure.toml").string(), {});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = summary();
  EXPECT_EQ(j["dim"], 3);
  EXPECT_EQ(j["n"], 4000);
  EXPECT_EQ(j["stress"].size(), 9u);
  EXPECT_GT(j["z"].get<double>(), 4.0);  // a jammed packing
  EXPECT_GT(j["pressure"].get<double>(), 0.0);
  EXPECT_EQ(j["contact_law"], "hertz_mindlin");
}

TEST_F(CliRun, SampleRoundTripKeepsTheState) {
  ASSERT_EQ(run("", {"test.kind=measure", "sample.from=" + kPack4000.string(), "output.vtk=false"}).code, 0);
  ASSERT_TRUE(std::filesystem::exists(*this / "out/final.sample"));
  const CliResult again = run("", {"test.kind=measure", "sample.from=out/final.sample", "output.vtk=false"}, "again");
  ASSERT_EQ(again.code, 0) << again.err;
  expect_same_3d_state(summary("out"), summary("again"));
}

TEST_F(CliRun, LammpsRoundTripKeepsTheState) {
  ASSERT_EQ(run("", {"test.kind=measure", "sample.from=" + kPack4000.string(), "output.vtk=false",
                     "output.save_sample=false", "output.lammps_data=true"})
                .code,
            0);
  ASSERT_TRUE(std::filesystem::exists(*this / "out/final.data"));
  const CliResult again = run("", {"test.kind=measure", "sample.from=out/final.data", "output.vtk=false",
                                   "output.save_sample=false", "output.lammps_data=true"},
                              "again");
  ASSERT_EQ(again.code, 0) << again.err;
  expect_same_3d_state(summary("out"), summary("again"));
  // Written from what was read, the file is a fixed point, but for the density column: it is
  // recomputed as m / V and moves by an ulp at each trip (2500 -> 2500.0000000000005 -> ...9).
  EXPECT_EQ(without_density(read_text(*this / "again/final.data")), without_density(read_text(*this / "out/final.data")));
}

TEST_F(CliRun, BenchDemReportsTimePerParticleStep) {
  const CliResult r = cli({"bench", "dem", "--sample", kPack4000.string(), "--steps", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(microseconds per particle-step: ([0-9.eE+-]+))"))) << r.out;
  EXPECT_GT(std::stod(m[1].str()), 0.0);
  EXPECT_NE(r.out.find("particles: 4000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps: 5"), std::string::npos) << r.out;
}

TEST_F(CliRun, BenchDemRejectsABadSample) {
  write_text(*this / "bad.data", "title\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n");
  const CliResult r = cli({"bench", "dem", "--sample", "bad.data", "--steps", "5"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.data:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace staircase::cli::testing
