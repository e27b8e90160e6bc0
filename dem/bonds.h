// Bonds between particles (model.md §5; docs/bonds.md): the bond table, creation from the
// defs, the two bond laws behind one stage function, the break test and the bonds' critical
// time step. Internal to dem/ (World's facade gives read-only views).
//
// Two laws, one interface (BondLaw):
//  * TimoshenkoBeam (default): a Timoshenko beam element between the two attachment points
//    (Brown, Chen & Ooi 2014). Forces and moments come from the TOTAL deformation measured
//    from the state at creation in a co-rotated element frame (Crisfield 1990; Battini &
//    Pacoste 2002): the frame's x axis is the current chord, its y and z axes follow the mean
//    rotation of the two ends. The element's 6 deformation modes are then the stretch and the
//    two end rotations relative to that frame, so the bond is exact under any rigid motion.
//  * ParallelBond: the incremental parallel bond of Potyondy & Cundall (2004), as in EDEM and
//    PFC: normal force from the total stretch, shear force and bending / twisting moments
//    accumulated from increments and re-projected onto the current bond plane each step.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dem/types.h"

namespace dem {

struct WorldState;  // dem/world_state.h

/// State of one bond.
enum class BondState : uint8_t { Intact, Broken };

/// How the step computes one bond (BondBlock::lane).
enum class BondLane : uint8_t {
  Inactive,            ///< broken (until compactBondLanes takes the lane out), or past the last bond
  ParallelLanes,       ///< parallel bond by the vectorised lane kernel (dem/bond_lanes.h)
  TimoshenkoLanes,     ///< Timoshenko beam by the vectorised lane kernel
  ParallelGeneral,     ///< parallel bond by the general kernel only: local damping
  TimoshenkoGeneral,   ///< likewise for the Timoshenko beam
};

/// Number of consecutive bonds in one BondBlock.
inline constexpr int kBondBlockSize = 64;

/// Per-bond doubles of a BondBlock (rows of BondBlock::field). Constants copied from the bond
/// table at creation, the parallel bond's history, and the loads of the last step.
enum BondField : int {
  // Constants. Stiffnesses: BondTable::stiffness[0], [3], [4], [5] (the parallel bond's shear
  // stiffness enters through kShearStepStiffness and kShearCompliance).
  kAxialStiffness, kTwistStiffness, kBendStiffness, kBendCoupling,
  kRestLength,        ///< L (unit: m)
  kContactFraction,   ///< r_A / (r_A + r_B)
  kBreakScale0,       ///< BondTable::breakScale, 6 rows
  kDashpotAxial = kBreakScale0 + 6,  ///< BondTable::dashpot, 4 rows: axial, shear, twist, bending
  kFrameAW = kDashpotAxial + 4,      ///< BondTable::localFrameA as w, x, y, z (Timoshenko)
  kFrameBW = kFrameAW + 4,           ///< BondTable::localFrameB as w, x, y, z
  /// BondTable::localAttachA and localAttachB (unit: m, body frames), 3 rows each; zero at a
  /// centre of mass (read only in a block with BondBlock::offsetCount > 0)
  kAttachAX = kFrameBW + 4, kAttachBX = kAttachAX + 3,
  /// ParallelBond: 1/(k_s A), 1/(k_s J), 1/(k_n I) for the strain energy (unit: m/N, 1/(N m))
  kShearCompliance = kAttachBX + 3, kTwistCompliance, kBendCompliance,
  /// ParallelBond: k_s A dt, k_s J dt, k_n I dt, the increments' factors (the time step is
  /// fixed at creation) (unit: N s/m, N m s)
  kShearStepStiffness, kTwistStepStiffness, kBendStepStiffness,
  // ParallelBond history (unused by TimoshenkoBeam), world frame, in two copies: the current
  // one at these rows + BondTable::historyOffset; the step writes the other one. The dashpot
  // rows at its end serve both laws.
  kNormalX,                          ///< unit normal A -> B of the last step, 3 rows
  kShearForceX = kNormalX + 3,       ///< elastic shear force on B (unit: N, in the bond plane), 3 rows
  kBendingMomentX = kShearForceX + 3,  ///< elastic bending moment on B (unit: N m, in the plane), 3 rows
  kTwistMoment = kBendingMomentX + 3,  ///< elastic twisting moment on B along the normal (unit: N m)
  /// Both laws: the dashpots' force on B (at the damping point, unit: N) and moment on B (unit:
  /// N m) of the step, world frame, 3 rows each; zero where undamped. The next step's books
  /// read them: the trapezoid of the dashpot loads (docs/energy.md).
  kDampingForceX = kTwistMoment + 1, kDampingMomentX = kDampingForceX + 3,
  kHistoryRows = kDampingMomentX + 3 - kNormalX,  ///< rows of one copy of the history
  // Loads of the last step (BondLoads; forceOnA = -forceOnB), world frame:
  kForceOnBX = kNormalX + 2 * kHistoryRows,  ///< total force on B, damping included (unit: N), 3 rows
  kTorqueOnAX = kForceOnBX + 3,       ///< total torque on A about its centre of mass (unit: N m), 3 rows
  kTorqueOnBX = kTorqueOnAX + 3,      ///< on B, 3 rows
  /// BondLoads::axialForce .. strainEnergy, 5 rows; the parallel bond's shear force, torsion and
  /// bending moment come from its history instead (the lane kernel leaves these rows).
  kAxialForce = kTorqueOnBX + 3,
  kShearMagnitude, kTorsion, kBendingMagnitude, kStrainEnergy,
  kBondFieldCount
};

/// The step's data of up to kBondBlockSize bonds, in bond order: at creation bond k is lane
/// k % kBondBlockSize of block k / kBondBlockSize; compactBondLanes then takes the broken bonds'
/// lanes out, moving the later lanes down in order (BondTable::slotOfBond and BondBlock::bond
/// map the two ways). One array of lanes per field, so that the step's loop over the lanes of a
/// block vectorises (dem/bond_stage.cpp).
struct BondBlock {
  int laneCount = 0;                    ///< lanes in use (kBondBlockSize but in the last block)
  int parallelLaneCount = 0;         ///< lanes of kind ParallelLanes
  int timoshenkoLaneCount = 0;       ///< lanes of kind TimoshenkoLanes
  int generalCount = 0;                 ///< lanes of kind ParallelGeneral or TimoshenkoGeneral
  /// Lanes with an end attached off its particle's centre of mass (a bond of a clump): the
  /// stage then turns the attachment points into the world frame for the lane kernels.
  int offsetCount = 0;
  /// Largest particle index of the block's ends: the gather reads four doubles from a 3-vector
  /// where it is not the last particle (the fourth, the next particle's, is dropped).
  int maxParticle = 0;
  BondLane lane[kBondBlockSize] = {};
  int bond[kBondBlockSize] = {};        ///< the bond (index into BondTable) of each lane
  int particleA[kBondBlockSize] = {};
  int particleB[kBondBlockSize] = {};
  double field[kBondFieldCount][kBondBlockSize] = {};
  /// The step's lanes that the lane kernels kept (1) or hand to the general kernel (0), and
  /// their dashpot dissipation (unit: J): from the first part of the stage to the second.
  double keep[kBondBlockSize] = {};
  double dampingPower[kBondBlockSize] = {};
};

/// Sum of the lane kernels' loads on one particle in the step (BondTable::endLoadSums):
/// padded to four doubles a vector, so that each bond adds to it by whole vector loads and
/// stores.
struct alignas(32) EndLoadSum {
  double force[4] = {};   ///< x, y, z, 0 (unit: N, world)
  double torque[4] = {};  ///< about the centre of mass (unit: N m, world)
};

/// Every bond of the World, SoA; all arrays are per bond, parallel, in creation order
/// (explicit WorldDef::bonds first, then the touching pairs found at creation, sorted by
/// particle pair). Broken bonds stay in the table with state Broken.
struct BondTable {
  std::vector<int> particleA;          ///< particle index of end A
  std::vector<int> particleB;          ///< particle index of end B
  std::vector<int> sphereA;            ///< sphere index of end A (attachment sphere)
  std::vector<int> sphereB;            ///< sphere index of end B
  std::vector<int> type;               ///< index into WorldDef::bondTypes
  std::vector<BondState> state;
  std::vector<Vec3> localAttachA;      ///< attachment point rel. A's COM (unit: m, A's body frame)
  std::vector<Vec3> localAttachB;      ///< attachment point rel. B's COM (unit: m, B's body frame)
  /// Bond frame at creation (x along A -> B) expressed in each end's body frame: the frame
  /// carried by end A is orientation[A] * localFrameA (equal for both ends at creation).
  std::vector<Quat> localFrameA;
  std::vector<Quat> localFrameB;
  std::vector<double> restLength;      ///< L (unit: m)
  std::vector<double> radius;          ///< r_b (unit: m)
  std::vector<double> contactFraction; ///< r_A / (r_A + r_B): where the parallel bond acts on the chord
  /// Stiffnesses. TimoshenkoBeam: {k1 axial N/m, k2 shear N/m, k3 coupling N, k4 torsion N m,
  /// k5 bending near end N m, k6 bending far end N m}. ParallelBond: {k_n A N/m, k_s A N/m,
  /// 0, k_s J N m, k_n I N m, 0}.
  std::vector<std::array<double, 6>> stiffness;
  std::vector<double> tensileStrength;     ///< drawn sigma_t,max (unit: Pa)
  std::vector<double> compressiveStrength; ///< drawn sigma_c,max (unit: Pa)
  std::vector<double> shearStrength;       ///< drawn tau_max (unit: Pa)
  /// Constants of the break test, so that each stress ratio is a multiply-add: {1/(A s_t),
  /// r_b/(I s_t), 1/(A s_c), r_b/(I s_c), 1/(A tau), r_b/(J tau)} (unit: 1/N, 1/(N m)).
  std::vector<std::array<double, 6>> breakScale;
  /// Dashpot coefficients of the FractionOfCritical convention, 2 zeta sqrt(k m*) per degree of
  /// freedom: {axial, shear (N s/m), twist, bending (N m s)}; zero for the other convention.
  std::vector<std::array<double, 4>> dashpot;
  /// The step's per-bond data in blocks of kBondBlockSize bonds: the constants above that the
  /// kernels read, the parallel bond's history, and the last step's loads.
  std::vector<BondBlock> blocks;
  /// Per bond: its lane in the blocks as block * kBondBlockSize + lane; -1 once a broken bond's
  /// lane has left them (compactBondLanes).
  std::vector<int> slotOfBond;
  /// Lanes of broken bonds still in the blocks (computed and dropped each step until
  /// compactBondLanes takes them out).
  int inactiveLanes = 0;
  /// Test hook: false leaves the broken bonds' lanes in the blocks (the layout of creation), so
  /// that tests can compare the compacted layout with it on the same world.
  bool compactLanes = true;
  /// 0 or kHistoryRows: which copy of the parallel bond's history in the blocks is current.
  /// The step reads it and writes the other in every lane (so that the vectorised loop needs
  /// no conditional stores, and a lane it hands to the general kernel still finds the last
  /// step's history), then swaps.
  int historyOffset = 0;
  /// Test hook: every bond through the general kernel (the one for attachment points off the
  /// centre of mass), so that tests can compare it with the lane kernels on the same world.
  bool generalKernelOnly = false;
  /// Per particle (sized at creation): the loads of the lanes that the vectorised scatter took
  /// in this step, added to WorldState::force and torque at the end of the bond stage and
  /// zeroed there. The
  /// scatter's bond-by-bond adds to the 3-vectors of WorldState took a quarter of the stage.
  std::vector<EndLoadSum> endLoadSums;
  /// Bond-steps computed by the lane kernels since creation (the rest took the general one).
  int64_t laneBondSteps = 0;
  // Output of the last step:
  /// Loads per bond (World::bondLoads), filled from the blocks when asked: valid when
  /// loadsCurrent, else stale.
  std::vector<BondLoads> loads;
  bool loadsCurrent = true;
  std::vector<BondBrokenEvent> events;   ///< bonds broken in the last step
  std::vector<BondBrokenEvent> history;  ///< every break since creation
  int intactCount = 0;
  /// per particle: largest eigenvalue of the body-frame inverse inertia of a clump (1/(kg m^2)),
  /// 0 for spheres (they use invInertiaIso)
  std::vector<double> clumpInverseInertia;
  double criticalTimeStep = 0.0;         ///< bondCriticalTimeStep at creation (unit: s); 0: no bonds
  int criticalBond = -1;                 ///< the bond that sets it
};

/// Field checks of the bond defs (bond types, rules, explicit bonds) as "item: field = value:
/// rule" lines; empty when fine. Called by validateWorldDef.
std::vector<std::string> checkBondDefs(const WorldDef& def);

/// Creates the bond table of `s` from s.def (particles and spheres already placed): explicit
/// bonds, then touching pairs if def.bondTouchingSpheres; draws the strengths; fills
/// s.excludedPairs; checks dt against the bonds' critical step. Throws DefinitionError.
void createBonds(WorldState& s);

/// Stage "bondForces": forces and moments of every intact bond on its two particles (added
/// to s.force / s.torque), energy terms, break test and events. Called by World::step
/// between computePairForces and computeWallForces.
void computeBondForces(WorldState& s);

/// Fills s.bonds.loads from the blocks if it is stale (World::bondLoads).
void updateBondLoads(WorldState& s);

/// Adds the external loads of World::setParticleLoad to s.force / s.torque (part of the
/// bondForces stage).
void applyParticleLoads(WorldState& s);

/// Critical time step of the bonds (unit: s): 2 / omega_max over the bond elements, each
/// with the 12x12 stiffness of its law and lumped end masses and rotational inertias shared
/// among the bonds of each particle (Irons' element bound: the assembled system's highest
/// frequency is below the highest element frequency), reduced for damping by
/// sqrt(1 + zeta^2) - zeta. 1e300 without bonds. `limitingBond` gets the bond index.
double bondCriticalTimeStep(const WorldState& s, int* limitingBond = nullptr);

/// The 12x12 stiffness of a bond in its local frame (x along the bond), DOFs ordered
/// (u_A, v_A, w_A, theta_xA, theta_yA, theta_zA, u_B, ..., theta_zB): the Timoshenko element
/// matrix (with K[7,5] = -k3, the sign corrected by Chen, Peng, Morrissey & Ooi 2022; docs/bonds.md), or the parallel
/// bond's (shear acting at the contact point at fraction `contactFraction` of L from A).
Eigen::Matrix<double, 12, 12> bondLocalStiffness(BondLaw law, const std::array<double, 6>& k,
                                                 double restLength, double contactFraction);

/// Stiffnesses of a bond (see BondTable::stiffness) of type `t`, length L and radius r_b.
std::array<double, 6> bondStiffness(const BondTypeDef& t, double restLength, double bondRadius);

/// Shear coefficient of a solid circle, Cowper (1966): kappa = 6(1+nu)/(7+6nu).
inline double cowperShearCoefficient(double poissonRatio) {
  return 6.0 * (1.0 + poissonRatio) / (7.0 + 6.0 * poissonRatio);
}

/// Rotation vector (unit: rad) of a unit quaternion, the shorter of the two rotations.
Vec3 rotationVectorFromQuat(const Quat& q);

}  // namespace dem
