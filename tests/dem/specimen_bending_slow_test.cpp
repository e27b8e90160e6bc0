// The four-point bending of tests/dem/specimen_bending_test.cpp at half and a third of the
// study's radius (2461 and 8678 particles: tens of seconds; label slow).
#include <gtest/gtest.h>

#include "tests/dem/specimen_bending.h"

namespace dem::test {
namespace {

TEST(SpecimenTissueBendingSlow, SameEIAtHalfAndAThirdOfTheStudysRadius) {
  const BendingResult coarse = fourPointBending(1.0);
  for (double h : {0.5, 1.0 / 3.0}) {
    const BendingResult fine = fourPointBending(h);
    EXPECT_EQ(fine.intactBonds, fine.bonds);
    EXPECT_NEAR(fine.measuredEI / fine.theoryEI, 1.0, 0.15) << "h = " << h;
    EXPECT_NEAR(fine.measuredEI / coarse.measuredEI, 1.0, 0.05) << "h = " << h;
  }
}

}  // namespace
}  // namespace dem::test
