#include "staircase/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "staircase/io/json_summary.hpp"
#include "temp_folder.hpp"

using namespace staircase;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t entries(const std::filesystem::path& folder) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(folder)) ++n;
  return n;
}

}  // namespace

TEST(AtomicFile, StaleTemporariesOfDeadWritersAreRemovedAndLiveOnesKept) {
  io::testing::TempFolder folder;
  std::filesystem::create_directories(folder / "sub");
  const auto dead = folder / "sub" / "summary.json.staircase-tmp-999999999";  // above any pid_max
  const auto live = folder / ("curve.csv.staircase-tmp-" + std::to_string(::getpid()));
  const auto other = folder / "notes.tmp.txt";
  // A user's file with a name like a temporary of other tools, its "pid" dead: not ours, kept.
  const auto users = folder / "sub" / "draft.tmp.999999999";
  for (const auto& p : {dead, live, other, users}) std::ofstream(p) << "x";
  EXPECT_EQ(io::remove_stale_temporaries(folder.path()), 1);
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(other));
  EXPECT_TRUE(std::filesystem::exists(users));
  EXPECT_EQ(io::remove_stale_temporaries(folder / "missing"), 0);
}

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  io::testing::TempFolder dir;
  io::write_file_atomically(dir / "a.txt", "hello\n");
  EXPECT_EQ(slurp(dir / "a.txt"), "hello\n");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicFile, ReplacesAnExistingFileWhole) {
  io::testing::TempFolder dir;
  io::write_file_atomically(dir / "a.txt", std::string(3 << 20, 'x'));  // larger than the writer's buffer
  io::write_file_atomically(dir / "a.txt", "short");
  EXPECT_EQ(slurp(dir / "a.txt"), "short");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicFile, ExceptionBeforeCommitLeavesTargetUntouchedAndRemovesTemporary) {
  io::testing::TempFolder dir;
  io::write_file_atomically(dir / "a.txt", "old");
  std::filesystem::path temporary;
  try {
    io::AtomicFileWriter w(dir / "a.txt");
    temporary = w.temporary();
    EXPECT_EQ(temporary.parent_path(), dir.path());
    EXPECT_NE(temporary.filename().string().find("a.txt.staircase-tmp-"), std::string::npos);
    w.write(std::string(2 << 20, 'y'));
    EXPECT_TRUE(std::filesystem::exists(temporary));
    throw std::runtime_error("simulated failure while writing");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(std::filesystem::exists(temporary));
  EXPECT_EQ(slurp(dir / "a.txt"), "old");
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(AtomicFile, MissingFolderThrowsSystemErrorNamingThePath) {
  io::testing::TempFolder dir;
  try {
    io::write_file_atomically(dir / "no_such_folder" / "a.txt", "x");
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_folder"), std::string::npos) << e.what();
  }
}

TEST(JsonSummary, WritesTwoSpaceIndentedJsonWithFinalNewline) {
  io::testing::TempFolder dir;
  nlohmann::json j;
  j["pressure"] = 1e5;
  j["grains"] = 4000;
  io::write_json_file(dir / "summary.json", j);
  const std::string text = slurp(dir / "summary.json");
  EXPECT_EQ(text, "{\n  \"grains\": 4000,\n  \"pressure\": 100000.0\n}\n");
  EXPECT_EQ(nlohmann::json::parse(text), j);
}
