// Config::with_overrides: more --set values applied to a parsed configuration, as `staircase run`
// does once the sample file has told the dimension, with the defaults of that dimension.
#include <gtest/gtest.h>

#include "staircase/core/errors.hpp"
#include "staircase/io/config.hpp"

namespace staircase::io {
namespace {

TEST(ConfigOverrides, TheDimensionSetAfterwardsGivesItsDefaultsAsIfSetAtOnce) {
  const std::string text = "[contact]\nfriction = 0.3\n";
  const Config later = Config::parse(text, "t").with_overrides({"sample.dim=3"});
  const Config at_once = Config::parse(text, "t", {"sample.dim=3"});
  EXPECT_EQ(later.dim(), 3);
  EXPECT_EQ(later.resolved_toml(), at_once.resolved_toml());
  EXPECT_NE(later.resolved_toml(), Config::parse(text, "t").resolved_toml());  // 3D defaults differ from 2D ones
}

TEST(ConfigOverrides, LaterOverridesWinAndTheFirstConfigurationIsUnchanged) {
  const Config first = Config::parse("", "t", {"contact.friction=0.3"});
  const Config second = first.with_overrides({"contact.friction=0.4"});
  EXPECT_DOUBLE_EQ(first.real("contact.friction"), 0.3);
  EXPECT_DOUBLE_EQ(second.real("contact.friction"), 0.4);
}

TEST(ConfigOverrides, AreCheckedLikeTheFirst) {
  const Config first = Config::parse("", "t");
  EXPECT_THROW(first.with_overrides({"contact.no_such_key=1"}), core::InputError);
  EXPECT_THROW(first.with_overrides({"sample.dim=4"}), core::InputError);
  EXPECT_THROW(first.with_overrides({"contact.friction"}), core::InputError);
}

}  // namespace
}  // namespace staircase::io
