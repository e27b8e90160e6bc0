// The tissue rule's internode in the linear elastic range (docs/specimen.md, "Any resolution"):
// four-point bending of the free internode by balanced loads, the curvature of the constant-
// moment zone against beam theory, M = EI kappa, at the study's radius and finer ones. In that
// zone there is no shear force, so the shear stiffness of the bonded structure does not enter.
//
// Beam theory's EI of the model (closed form): the bonds carry the tissue's areas times the
// rule's factors (f_b bark, f_p pith: the bonds' mean section area per tissue area); along a
// bark column the clumps are rigid over their spacing s and the bonds span 2 r of the pitch
// s + 2 r, so a column is stiffer than its mean crossing area by ((s + 2 r) / 2 r)^2 (2.25 at
// s = r, at every r); the pith's layers touch (factor 1):
//   EI = E_bark_axial f_b ((s + 2r) / 2r)^2 I_bark + E_pith_axial f_p I_pith,
// I_bark and I_pith of the tissue's annulus and disc. The thin-ring error of the bark's rings
// and the bark tangential bonds' share are left out of it (within the tolerance below).
#include <gtest/gtest.h>

#include "tests/dem/specimen_bending.h"

namespace dem::test {
namespace {

// Tolerances: 15 % against the closed form (which leaves out the tangential bonds' share and
// the thin-ring error: measured +8 % and +12 %), 5 % between radii (measured 3 %).
TEST(SpecimenTissueBending, SameEIAtTheStudysRadiusAndTwoThirdsOfIt) {
  const BendingResult coarse = fourPointBending(1.0);
  const BendingResult fine = fourPointBending(2.0 / 3.0);
  for (const BendingResult* b : {&coarse, &fine}) {
    EXPECT_EQ(b->intactBonds, b->bonds);  // linear range: nothing breaks
    EXPECT_NEAR(b->measuredEI / b->theoryEI, 1.0, 0.15);
  }
  EXPECT_NEAR(fine.measuredEI / coarse.measuredEI, 1.0, 0.05);
}

}  // namespace
}  // namespace dem::test
