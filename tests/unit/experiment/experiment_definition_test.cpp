// The configuration read once into the definitions the runners use (experiment_definition.hpp,
// static_config.hpp): each key lands in its field, in the sample's units, and bad values are refused
// as the runners refused them.
#include <gtest/gtest.h>

#include <string>

#include "staircase/core/errors.hpp"
#include "staircase/experiment/experiment_definition.hpp"
#include "staircase/experiment/static_config.hpp"
#include "staircase/io/config.hpp"

namespace staircase::experiment {
namespace {

io::Config config(std::initializer_list<std::string> sets) { return io::Config::parse("", "test", sets); }

TEST(ExperimentDefinition, ReadsTheKindTheCriterionAndTheOutputs) {
  const ExperimentDef def = experiment_definition(config({"test.kind=biaxial_sic", "sample.pressure=2.5",
                                                          "test.tolerance=1e-6", "output.vtk=true",
                                                          "output.vtk_interval=400", "output.indeterminacy=true",
                                                          "output.checkpoint_interval=10000", "test.ncc=true"}));
  EXPECT_EQ(def.kind, TestKind::biaxial_sic);
  EXPECT_EQ(def.pressure, 2.5);
  EXPECT_EQ(def.criterion.tolerance, 1e-6);
  EXPECT_EQ(def.criterion.reference_pressure, 2.5);
  EXPECT_TRUE(def.output.vtk);
  EXPECT_EQ(def.output.vtk_interval, 400);
  EXPECT_TRUE(def.output.indeterminacy);
  EXPECT_EQ(def.output.checkpoint_interval, 10000);
  EXPECT_TRUE(def.ncc);
  EXPECT_TRUE(def.prepare_first);  // no sample.from
}

TEST(ExperimentDefinition, AGivenSampleIsNotPreparedAndUnloadPointsAreKept) {
  const ExperimentDef def = experiment_definition(
      config({"test.kind=biaxial_sic", "sample.from=some.sample", "test.unload_at=0.2,0.4", "test.unload_by=0.1"}));
  EXPECT_FALSE(def.prepare_first);
  ASSERT_EQ(def.unload_at.size(), 2u);
  EXPECT_DOUBLE_EQ(def.unload_at[0], 0.2);
  EXPECT_DOUBLE_EQ(def.unload_at[1], 0.4);
}

TEST(ExperimentDefinition, UnloadPointsWithoutADecreaseAreRefused) {
  EXPECT_THROW(experiment_definition(config({"test.kind=biaxial_sic", "test.unload_at=0.3"})), core::InputError);
}

TEST(StaticDefinitions, TheSemPathTakesItsLoadsInUnitsOfThePressure) {
  const io::Config c = config({"test.kind=sem", "test.max_q_over_p=0.8", "test.dq_over_p=0.02",
                               "test.unload_by=0.1", "test.sliding_rule=associated"});
  const sem::SemDef def = sem_definition(c, 2.0, {0.3});
  EXPECT_DOUBLE_EQ(def.pressure, 2.0);
  EXPECT_DOUBLE_EQ(def.max_q, 1.6);
  EXPECT_DOUBLE_EQ(def.record_dq, 0.04);
  ASSERT_EQ(def.unload_at.size(), 1u);
  EXPECT_DOUBLE_EQ(def.unload_at[0], 0.6);
  EXPECT_DOUBLE_EQ(def.unload_by, 0.2);
  EXPECT_EQ(def.parts.sliding_rule, sem::SlidingRule::associated);
}

TEST(StaticDefinitions, TheLimitAnalysisTakesItsPyramidAndCheck) {
  const YieldDef def = yield_definition(config({"test.kind=yield", "test.pyramid_faces=12", "test.limit_check=true"}), 1.5);
  EXPECT_EQ(def.limit.pressure, 1.5);
  EXPECT_EQ(def.limit.pyramid_faces, 12);
  EXPECT_TRUE(def.kinematic_check);
}

}  // namespace
}  // namespace staircase::experiment
