// A cheap first test for non-finite bond loads, for the runner's watch of every number
// (apps/state_watch.h): the sums that every intact bond's loads and strain energy enter.
#pragma once

namespace dem {

class World;

/// Whether the particles' forces and torques of the last step (each intact bond adds its loads
/// to both its ends) and the bonds' elastic energy (the sum of the intact bonds' strain
/// energies) are all finite. A NaN or an infinity stays non-finite in a sum (inf - inf is NaN),
/// so a bond whose loads or strain energy are not finite makes this false; false does not say
/// that a bond is to blame (another load, or an overflow of finite ones): World::bondLoads
/// says which. About 2 k instructions for the Charpy cut's 295 particles, against some 90 k
/// for the load views of its 830 bonds.
bool bondLoadSumsFinite(const World& world);

}  // namespace dem
