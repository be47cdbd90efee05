// The load program of the SIC test: integer multiples of dq up to max_q, unloading branches that
// go down by unload_by (to q = 0 at most) and back through the reversal level, every step one dq,
// and no overflow whatever the ratios.
#include "staircase/loading/biaxial_sic.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace staircase::loading {
namespace {

SicDef definition(double dq, double max_q) {
  SicDef def;
  def.dq = dq;
  def.max_q = max_q;
  return def;
}

TEST(SicLoadProgram, RisesByMultiplesOfDqToMaxQ) {
  const auto program = sic_load_program(definition(0.25, 1.0));
  ASSERT_EQ(program.size(), 4u);
  for (std::size_t k = 0; k < program.size(); ++k) {
    EXPECT_DOUBLE_EQ(program[k].first, 0.25 * static_cast<double>(k + 1));
    EXPECT_FALSE(program[k].second);
  }
}

TEST(SicLoadProgram, UnloadsByUnloadByAndComesBack) {
  SicDef def = definition(0.1, 0.5);
  def.unload_at = {0.3};
  def.unload_by = 0.2;
  const auto program = sic_load_program(def);
  const std::vector<std::pair<double, bool>> expected = {{0.1, false}, {0.2, false}, {0.3, false},
                                                         {0.2, true},  {0.1, true},  {0.2, false},
                                                         {0.3, false}, {0.4, false}, {0.5, false}};
  ASSERT_EQ(program.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(program[k].first, expected[k].first, 1e-15) << "increment " << k;
    EXPECT_EQ(program[k].second, expected[k].second) << "increment " << k;
  }
}

TEST(SicLoadProgram, AnUnloadingBranchLongerThanTheLoadEndsAtZero) {
  SicDef def = definition(0.1, 0.3);
  def.unload_at = {0.2};
  def.unload_by = 1e300;  // beyond any level: down to q = 0, no overflow
  const auto program = sic_load_program(def);
  // 0.1, 0.2, then down 0.1, 0.0, up 0.1, 0.2, then 0.3.
  ASSERT_EQ(program.size(), 7u);
  EXPECT_DOUBLE_EQ(program[3].first, 0.0);
  EXPECT_TRUE(program[3].second);
  EXPECT_DOUBLE_EQ(program[5].first, 0.2);
  EXPECT_DOUBLE_EQ(program[6].first, 0.3);
  for (std::size_t k = 1; k < program.size(); ++k)  // every step one dq
    EXPECT_NEAR(std::abs(program[k].first - program[k - 1].first), 0.1, 1e-12) << "increment " << k;
}

TEST(SicLoadProgram, GoesOnFromTheLoadTheSampleCarries) {
  SicDef def = definition(0.1, 0.8);
  def.start_q = 0.5;
  def.unload_at = {0.3, 0.7};  // 0.3 is behind the start: passed already
  def.unload_by = 0.1;
  const auto program = sic_load_program(def);
  const std::vector<std::pair<double, bool>> expected = {{0.6, false}, {0.7, false}, {0.6, true}, {0.7, false}, {0.8, false}};
  ASSERT_EQ(program.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(program[k].first, expected[k].first, 1e-15) << "increment " << k;
    EXPECT_EQ(program[k].second, expected[k].second) << "increment " << k;
  }
  def.start_q = 0.8;  // nothing left to load
  EXPECT_THROW(sic_load_program(def), std::invalid_argument);
}

TEST(SicLoadProgram, RefusesARatioThatWouldOverflow) {
  EXPECT_THROW(sic_load_program(definition(1e-20, 1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace staircase::loading
