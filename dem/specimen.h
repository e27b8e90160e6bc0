// The internode builder (model.md §1-3, §5; docs/specimen.md): the bonded-particle model of
// a maize-stalk internode, a cylinder of diameter D and length L along the world x axis
// (from x = 0 to x = L, axis through y = z = 0), made of
//  * bark: a ring of columns at the outer radius (outer sphere surface at D/2) of rigid
//    two-sphere clumps P1 and P2 (axis along x), P1 and P2 columns alternating around the
//    ring, the P2 columns shifted along x by half a clump pitch (the zip-fastener offset);
//  * pith: cross-sections (layers) of single spheres inside the bark, P3 and P4 layers
//    alternating along x; each layer is concentric rings, the outer one touching the bark;
//  * bonds between every pair of particles whose spheres touch within a gap tolerance,
//    typed by the particle-type pair (model.md §5, Tables 4-6).
// It returns a WorldDef fragment (materials, interactions, templates, particles, bond types,
// bond rules, bonds) that a caller completes with walls, time step and gravity.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/types.h"

namespace dem {

/// Bond types of the study (model.md §5): index 0 bark axial (P1:P1, P2:P2), 1 bark
/// tangential (P1:P2), 2 pith axial (P3:P4), 3 pith tangential (P3:P3, P4:P4), 4 pith to
/// bark (P1/P2 : P3/P4). Damping 0.5 as a fraction of critical; CoV 0.
std::array<BondTypeDef, 5> studyInternodeBondTypes(BondLaw law = BondLaw::TimoshenkoBeam);

/// How the layout and the bond and particle parameters follow the sphere radius
/// (docs/specimen.md, "Any resolution").
enum class ResolutionRule {
  /// The study's layout at any r: one bark ring of clumps of radius r at the outer surface
  /// (its thickness 2 r), the bond types' radius multipliers and the densities as given.
  Study,
  /// The tissue, independent of r: a bark of thickness barkThickness filled with as many
  /// rings as fit; each bond type's radius multiplier and each material's density set so that
  /// the bonds' section area (axial types), the bonds' volume (the others) and the mass per
  /// material equal those of the study's layout at referenceRadius. At r = referenceRadius
  /// the build is that of Study, bit for bit.
  Tissue,
};

/// Parameters of the builder. Defaults: the study's first internode (model.md §1-3).
struct InternodeDef {
  double diameter = 24.80e-3;        ///< D (unit: m)
  double length = 120.63e-3;         ///< L (unit: m)
  double sphereRadius = 2.57623e-3;  ///< r of every sphere (unit: m)
  double clumpSpacing = 0.0;         ///< centre spacing of a bark clump's two spheres (unit: m); 0: r
  int barkColumns = 0;               ///< even; 0: as many as fit around the ring without overlap
  double pithLayerPitch = 0.0;       ///< axial pitch of the pith layers (unit: m); 0: 2 r (touching)
  int pithOuterRingCount = 0;        ///< spheres of the outer pith ring; 0: as many as fit
  double pithRingPhase = 0.0;        ///< angle of the first sphere of each ring from +y (unit: rad)
  /// Particles whose spheres are apart by at most bondGapTolerance * r (surface gap) are
  /// bonded (the ring layout leaves small gaps: docs/specimen.md).
  double bondGapTolerance = 0.2;
  double barkShearModulus = 1.0e8;   ///< G of bark particles (unit: Pa), Table 2
  double pithShearModulus = 1.0e6;   ///< G of pith particles (unit: Pa), Table 2
  double poissonRatio = 0.25;        ///< nu of both, Table 2
  double density = 2650.0;           ///< rho of both (unit: kg/m^3), Table 2
  double realMass = 42.52e-3;        ///< mass of the real specimen (unit: kg), Table 1
  /// > 0: scale the density so that the model's mass equals this (unit: kg).
  double targetMass = 0.0;
  double restitution = 0.5;          ///< contacts, Table 3
  double friction = 0.3;             ///< contacts, Table 3
  double rollingFriction = 0.01;     ///< contacts, Table 3
  std::array<BondTypeDef, 5> bondTypes = studyInternodeBondTypes();  ///< see studyInternodeBondTypes
  uint64_t seed = 0;                 ///< WorldDef::bondSeed (strength draw)
  ResolutionRule resolutionRule = ResolutionRule::Study;
  /// Tissue rule: the sphere radius of the study's layout that defines the tissue (unit: m).
  double referenceRadius = 2.57623e-3;
  /// Tissue rule: the bark's thickness (unit: m); 0: 2 x referenceRadius, the study's 5.15 mm.
  double barkThickness = 0.0;
  /// > 0: each bark ring and each pith ring turned about the axis by its own random angle
  /// (within one column's or one sphere's spacing), drawn from this seed: layouts of the same
  /// tissue for a spread of results. 0: the rings as laid (column 0 at +y).
  uint64_t layoutSeed = 0;
};

/// The tissue's figures (closed forms) beside the built model's (docs/specimen.md). Bark: the
/// annulus R_i <= rho <= D/2 with R_i = D/2 - barkThickness; pith: the disc rho <= R_i.
struct TissueFigures {
  double barkThickness = 0.0;        ///< (unit: m)
  double barkArea = 0.0;             ///< pi (R_o^2 - R_i^2) (unit: m^2)
  double pithArea = 0.0;             ///< pi R_i^2 (unit: m^2)
  double barkSecondMoment = 0.0;     ///< pi/4 (R_o^4 - R_i^4) (unit: m^4)
  double pithSecondMoment = 0.0;     ///< pi/4 R_i^4 (unit: m^4)
  /// Built: the annulus the bark spheres span (innermost sphere surface to the outermost) and
  /// the disc the pith spheres span (unit: m^2).
  double builtBarkArea = 0.0;
  double builtPithArea = 0.0;
  /// Bonds' section area of each bond type, cos^2-weighted (cos of the bond's angle to the
  /// axis), the mean over planes across the middle half of the length (unit: m^2).
  std::array<double, 5> meanSectionArea{};
  /// Summed bond volume (pi r_b^2 times the centre distance) of each bond type (unit: m^3).
  std::array<double, 5> bondVolume{};
  /// Area factors of the tissue: bark axial and pith axial section areas per tissue area.
  double barkAreaFactor = 0.0;
  double pithAreaFactor = 0.0;
  /// The tissue's EI as the bonds carry it: E_bark_axial f_b I_bark + E_pith_axial f_p I_pith,
  /// f the area factors (unit: N m^2).
  double bendingStiffness = 0.0;
  /// The model's section EI (as sectionBendingStiffness), the mean over the same planes
  /// (unit: N m^2): one plane sees all, half or none of the bark columns' bonds.
  double meanSectionBendingStiffness = 0.0;
  std::array<double, 2> materialMass{};  ///< bark, pith of the model (unit: kg)
};

/// The built model and its figures.
struct InternodeModel {
  WorldDef fragment;                 ///< materials 0 bark, 1 pith; templates 0..3 = P1..P4
  std::array<int, 4> particleCounts{};  ///< P1, P2, P3, P4
  std::array<int, 5> bondCounts{};      ///< by bond type index (studyInternodeBondTypes)
  int barkColumns = 0;               ///< of the outer bark ring
  int barkRings = 1;
  std::vector<int> barkColumnsPerRing;  ///< outer ring first
  std::vector<double> barkRingRadii;    ///< centre radius of each ring, outer first (unit: m)
  std::array<double, 5> radiusMultipliers{};  ///< of the bond types, as built
  int pithLayers = 0;
  int pithPerLayer = 0;
  double modelMass = 0.0;            ///< (unit: kg) at the density used
  double realMass = 0.0;             ///< (unit: kg)
  double densityUsed = 0.0;          ///< (unit: kg/m^3)
  /// Second moment of area of the mid-length section as the bonds carry it: sum over the
  /// bonds crossing the plane x = L/2 of cos^2(a) (A_b y^2 + I_b), y from the centroid of
  /// the crossing areas, a the bond's angle to the axis (unit: m^4).
  double sectionSecondMoment = 0.0;
  double sectionBendingStiffness = 0.0;  ///< the same sum weighted by each bond's E (unit: N m^2)
  double solidSecondMoment = 0.0;    ///< pi D^4 / 64 of the solid section (unit: m^4)
  int sectionBondCount = 0;          ///< bonds crossing the mid-length plane
  double minUnbondedGap = 0.0;       ///< smallest surface gap of two unbonded spheres (unit: m)
  TissueFigures tissue;              ///< computed under either rule
  std::array<double, 2> densities{};   ///< bark, pith as built (unit: kg/m^3)
  int unbondedParticles = 0;         ///< particles without any bond
  std::string report;                ///< the figures above as text, one per line
};

/// Builds the internode model; throws DefinitionError (item, field, value, rule) on bad
/// parameters (e.g. a diameter too small for one bark ring and one pith sphere).
InternodeModel buildInternode(const InternodeDef& def);

}  // namespace dem
