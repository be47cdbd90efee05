// What a resume or an extended ensemble counts as another configuration (experiment/checkpoint.hpp):
// a changed value, but not a key that a later version added at its default.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "staircase/experiment/checkpoint.hpp"
#include "staircase/io/config.hpp"

namespace staircase::experiment {
namespace {

std::string resolved(std::initializer_list<std::string> sets) {
  return io::Config::parse("", "test", sets).resolved_toml();
}

// The resolved text without the line of one key, as an older version that lacked it wrote it.
std::string without_key(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + " = ", 0) != 0) out << line << "\n";
  return out.str();
}

TEST(ConfigDifferences, AChangedValueIsNamedWithBothValues) {
  const std::string d = config_differences(resolved({"contact.friction=0.25"}), resolved({"contact.friction=0.5"}), "ensemble");
  EXPECT_EQ(d, "contact.friction = 0.5 (ensemble: 0.25)");
}

TEST(ConfigDifferences, ProgressAndThreadsChangeNoResult) {
  EXPECT_EQ(config_differences(resolved({"integration.threads=1"}), resolved({"integration.threads=2"}), "ensemble"), "");
}

TEST(ConfigDifferences, AKeyAddedSinceAtItsDefaultIsTheSameConfiguration) {
  const std::string now = resolved({});
  const std::string older = without_key(now, "wall_friction");
  ASSERT_NE(older, now);
  EXPECT_EQ(config_differences(older, now, "ensemble"), "");
}

TEST(ConfigDifferences, AKeyAddedSinceAndSetIsAnotherConfiguration) {
  const std::string older = without_key(resolved({}), "wall_friction");
  const std::string now = resolved({"contact.wall_friction=0.25"});
  EXPECT_EQ(config_differences(older, now, "ensemble"), "contact.wall_friction = 0.25 (ensemble: absent)");
}

TEST(ConfigDifferences, AKeyGoneSinceIsAnotherConfiguration) {
  const std::string before = resolved({});
  const std::string now = without_key(before, "wall_friction");
  EXPECT_NE(config_differences(before, now, "ensemble").find("contact.wall_friction = absent"), std::string::npos);
}

}  // namespace
}  // namespace staircase::experiment
