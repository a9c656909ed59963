// The recorder's step accounting with plain numbers, no DDS.
#include <gtest/gtest.h>

#include "recorder/step_ledger.hpp"

namespace rotorguard::recorder {
namespace {

TEST(StepLedger, MissingStepsBetweenBatchesAreCountedPerPlant) {
  StepLedger l;
  l.on_batch(1, 0, false);
  l.on_batch(2, 40, false);  // a plant first heard mid-run: no gap before it
  l.on_batch(1, 1, false);
  l.on_batch(1, 4, false);   // 2 and 3 missing
  l.on_batch(2, 41, false);
  l.on_batch(2, 50, false);  // 42..49 missing
  l.on_batch(1, 4, false);   // a repeat: no gap, and none negative
  l.on_batch(1, 5, false);
  EXPECT_EQ(l.batches(), 8u);
  EXPECT_EQ(l.step_gaps(), 2u + 8u);
  EXPECT_EQ(l.plants(), 2u);
}

TEST(StepLedger, APlantWithoutItsFinalStepIsUnfinished) {
  StepLedger l;
  EXPECT_EQ(l.unfinished_plants(), 0u);
  l.on_batch(1, 0, false);
  l.on_batch(2, 0, false);
  EXPECT_EQ(l.unfinished_plants(), 2u);
  l.on_batch(1, 1, true);
  EXPECT_EQ(l.unfinished_plants(), 1u);
  l.on_batch(1, 1, true);  // the last step again
  EXPECT_EQ(l.unfinished_plants(), 1u);
  l.on_batch(2, 7, true);
  EXPECT_EQ(l.unfinished_plants(), 0u);
  EXPECT_EQ(l.step_gaps(), 6u);
}

}  // namespace
}  // namespace rotorguard::recorder
