// Bond laws (dem/bond_*.cpp): stiffness matrix, small-motion agreement with it, exact balance
// of every bond, rigid motion leaves bonds unloaded, single bonds broken in each mode at the
// criterion's load, contact after a break, strength draw, energy terms, definition errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "dem/bonds.h"
#include "dem/dem.h"
#include "dem/specimen.h"
#include "dem/world_state.h"

namespace dem {
namespace {

constexpr double kR = 5e-3;
constexpr BondLaw kLaws[2] = {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond};

/// Spheres of radius kR at `positions`, touching pairs bonded by one bond type.
WorldDef spheresDef(const std::vector<Vec3>& positions, const BondTypeDef& bond) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"sphere", 1000.0, 1e9, 0.3});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), kR}}, 0});
  for (const Vec3& p : positions) def.particles.push_back(ParticleDef{0, p, Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.bondTypes.push_back(bond);
  def.bondTypeRules.push_back(BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.gravity.setZero();
  def.timeStep = 1e-6;
  return def;
}

BondTypeDef bondType(BondLaw law, double damping = 0.0) {
  BondTypeDef b;
  b.name = "test";
  b.law = law;
  b.youngsModulus = 1e9;
  b.poissonRatio = 0.3;
  b.dampingCoefficient = damping;
  return b;
}

void clamp(World& world, int i) {
  WorldState& s = world.stateUnchecked();
  s.invMass[i] = 0.0;
  s.invInertiaIso[i] = 0.0;
  s.invInertiaBody[i].setZero();
  s.isotropic[i] = 1;
  s.velocity[i].setZero();
  s.angularMomentum[i].setZero();
  s.angularVelocity[i].setZero();
  fillCoordinateArrays(s);  // the integrator's per-coordinate copies
}

TEST(Bonds, StiffnessMatrixSymmetricWithRigidNullSpace) {
  const double L = 2 * kR;
  for (BondLaw law : kLaws) {
    const std::array<double, 6> k = bondStiffness(bondType(law), L, kR);
    const Eigen::Matrix<double, 12, 12> K = bondLocalStiffness(law, k, L, 0.5);
    EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
    // Rigid translations and rotations (about A; B at x = L) produce no force.
    for (int a = 0; a < 3; ++a) {
      Eigen::Matrix<double, 12, 1> t = Eigen::Matrix<double, 12, 1>::Zero();
      t(a) = t(6 + a) = 1.0;
      EXPECT_LT((K * t).norm(), 1e-12 * K.norm()) << "translation " << a;
      Eigen::Matrix<double, 12, 1> r = Eigen::Matrix<double, 12, 1>::Zero();
      Vec3 axis = Vec3::Zero();
      axis[a] = 1.0;
      const Vec3 moveB = axis.cross(Vec3(L, 0, 0));
      for (int c = 0; c < 3; ++c) {
        r(3 + c) = r(9 + c) = axis[c];
        r(6 + c) = moveB[c];
      }
      EXPECT_LT((K * r).norm(), 1e-12 * K.norm() * L) << "rotation " << a;
    }
    if (law == BondLaw::TimoshenkoBeam) {
      // The corrected sign of K[7,5] (Chen, Peng, Morrissey & Ooi 2022; docs/bonds.md): F_ay + F_by = 0 under theta_az.
      EXPECT_EQ(K(7, 5), -k[2]);
      EXPECT_EQ(K(1, 5) + K(7, 5), 0.0);
      EXPECT_NEAR(k[3], 1e9 / 2.6 * M_PI * std::pow(kR, 4) / 2.0 / L, 1e-9);  // GJ/L = EI/(L(1+nu))
    }
  }
}

TEST(Bonds, SmallMotionMatchesStiffnessMatrix) {
  // A bond along a skew direction; a small random motion of both ends over one step; the
  // loads must be -K d in the bond's frame (to the first order of d).
  const Vec3 dir = Vec3(1.0, 2.0, -1.0).normalized();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (BondLaw law : kLaws) {
    World world(spheresDef({Vec3::Zero(), 2.0 * kR * dir}, bondType(law)));
    ASSERT_EQ(world.bondCount(), 1);
    WorldState& s = world.stateUnchecked();
    const double dt = s.dt;
    Eigen::Matrix<double, 12, 1> dLocal;
    const Mat3 frame = Quat::FromTwoVectors(Vec3::UnitX(), dir).toRotationMatrix();
    for (int e = 0; e < 2; ++e) {
      const Vec3 v = 1e-3 * Vec3(u(rng), u(rng), u(rng));   // 1e-9 m in one step
      const Vec3 w = 1e-1 * Vec3(u(rng), u(rng), u(rng));   // 1e-7 rad in one step
      s.velocity[e] = v;
      s.angularVelocity[e] = w;
      s.position[e] += v * dt;
      s.orientation[e] = quatFromRotationVector(w * dt) * s.orientation[e];
      dLocal.segment<3>(6 * e) = frame.transpose() * (v * dt);
      dLocal.segment<3>(6 * e + 3) = frame.transpose() * (w * dt);
      s.force[e].setZero();
      s.torque[e].setZero();
    }
    computeBondForces(s);
    const Eigen::Matrix<double, 12, 12> K =
        bondLocalStiffness(law, s.bonds.stiffness[0], s.bonds.restLength[0], s.bonds.contactFraction[0]);
    const Eigen::Matrix<double, 12, 1> expected = -K * dLocal;
    const BondLoads& L = world.bondLoads()[0];
    Eigen::Matrix<double, 12, 1> got;
    got << frame.transpose() * L.forceOnA, frame.transpose() * L.torqueOnA, frame.transpose() * L.forceOnB,
        frame.transpose() * L.torqueOnB;
    EXPECT_LT((got - expected).norm(), 1e-5 * expected.norm()) << "law " << static_cast<int>(law) << "\n"
                                                               << got.transpose() << "\n" << expected.transpose();
  }
}

/// A short bonded internode (clumps and spheres, all five bond types).
WorldDef shortInternode(BondLaw law, double length = 0.03) {
  InternodeDef in;
  in.length = length;
  in.bondTypes = studyInternodeBondTypes(law);
  InternodeModel model = buildInternode(in);
  WorldDef def = model.fragment;
  def.gravity.setZero();
  def.timeStep = 2e-7;
  return def;
}

TEST(Bonds, EveryBondBalancesForceAndMoment) {
  // Random velocities deform the bonds (damping on); each bond's loads on its two ends
  // must sum to zero, as forces and as moments about an arbitrary point.
  for (BondLaw law : kLaws) {
    World world(shortInternode(law));
    ASSERT_GT(world.bondCount(), 100);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < world.particleCount(); ++i)
      world.setParticleVelocity(i, 0.05 * Vec3(u(rng), u(rng), u(rng)), 20.0 * Vec3(u(rng), u(rng), u(rng)));
    const Vec3 point(0.1, -0.2, 0.3);
    double maxForce = 0.0, worstF = 0.0, worstM = 0.0;
    for (int step = 0; step < 300; ++step) {
      ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
      const auto loads = world.bondLoads();
      for (int k = 0; k < world.bondCount(); ++k) {
        const BondInfo info = world.bondInfo(k);
        const BondLoads& L = loads[k];
        const Vec3 xa = world.positions()[info.particleA], xb = world.positions()[info.particleB];
        const double scale = L.forceOnA.norm() + L.forceOnB.norm();
        maxForce = std::max(maxForce, scale);
        worstF = std::max(worstF, (L.forceOnA + L.forceOnB).norm());
        const Vec3 m = L.torqueOnA + (xa - point).cross(L.forceOnA) + L.torqueOnB + (xb - point).cross(L.forceOnB);
        worstM = std::max(worstM, m.norm() / (scale * 0.4 + L.torqueOnA.norm() / 1e-3 + 1e-300));
      }
    }
    std::printf("balance, law %d: max |F_A + F_B| %.3e of %.3e N, max moment residual %.3e (relative)\n",
                static_cast<int>(law), worstF, maxForce, worstM);
    EXPECT_GT(maxForce, 1e-3);           // the bonds are loaded
    EXPECT_LE(worstF, 1e-14 * maxForce);  // equal and opposite by construction
    EXPECT_LT(worstM, 1e-12);             // relative to force x lever (0.4 m) and moments
  }
}

TEST(Bonds, RigidRotationLeavesBondsUnloaded) {
  // The internode turned kinematically as one rigid body, two full turns about a skew axis:
  // every bond force and moment must stay zero to round-off (large rotation: co-rotated
  // total formulation; parallel bond: objective increments and re-projection).
  for (BondLaw law : kLaws) {
    World world(shortInternode(law, 120.63e-3));  // the whole study internode
    WorldState& s = world.stateUnchecked();
    const int n = world.particleCount();
    const std::vector<Vec3> x0(s.position.begin(), s.position.end());
    const std::vector<Quat> q0(s.orientation.begin(), s.orientation.end());
    const Vec3 centre(0.06, 0.001, -0.002);
    const Vec3 axis = Vec3(0.3, -1.0, 0.5).normalized();
    const int stepsPerTurn = 2000;
    const double omega = 2.0 * M_PI / (stepsPerTurn * s.dt);
    double worstF = 0.0, worstM = 0.0;
    for (int step = 1; step <= 2 * stepsPerTurn; ++step) {
      const Quat r(Eigen::AngleAxisd(omega * s.dt * step, axis));
      for (int i = 0; i < n; ++i) {
        s.position[i] = centre + r * (x0[i] - centre);
        s.orientation[i] = r * q0[i];
        s.velocity[i] = (omega * axis).cross(s.position[i] - centre);
        s.angularVelocity[i] = omega * axis;
        s.force[i].setZero();
        s.torque[i].setZero();
      }
      computeBondForces(s);
      for (const BondLoads& L : world.bondLoads()) {
        worstF = std::max({worstF, L.forceOnA.norm(), L.forceOnB.norm()});
        worstM = std::max({worstM, L.torqueOnA.norm(), L.torqueOnB.norm()});
      }
    }
    std::printf("rigid rotation, law %d: max bond force %.3e N, max moment %.3e N m\n", static_cast<int>(law), worstF, worstM);
    // Scale: a stretch of 1e-9 r in a bark bond gives about 2.6e-10 N.
    EXPECT_LT(worstF, 1e-9) << "law " << static_cast<int>(law);
    EXPECT_LT(worstM, 1e-12) << "law " << static_cast<int>(law);
    EXPECT_EQ(world.intactBondCount(), world.bondCount());
  }
}

/// Two bonded spheres along x; sphere 0 clamped; sphere 1 loaded by a force and torque
/// ramped from zero at `rate` per second. Returns the load factor at the break (the ramp
/// value), and the event.
struct Break { double factor = -1.0; BondBrokenEvent event; bool contactAfter = false; };
Break loadToFailure(BondLaw law, const BondTypeDef& type, const Vec3& force, const Vec3& torque) {
  WorldDef def = spheresDef({Vec3::Zero(), Vec3(2 * kR, 0, 0)}, type);
  World world(def);
  clamp(world, 0);
  (void)law;
  const double duration = 5e-3;  // ramp 0 -> 1 in `duration`: ~100 periods of the stiffest mode
  Break out;
  while (world.time() < 2.0 * duration) {
    const double f = world.time() / duration;
    world.setParticleLoad(1, f * force, f * torque);
    EXPECT_EQ(world.step(), kStepOk);
    if (out.factor < 0.0 && !world.bondBrokenEvents().empty()) {
      out.factor = f;
      out.event = world.bondBrokenEvents()[0];
      EXPECT_TRUE(world.stateUnchecked().excludedPairs.empty());
    }
    if (out.factor >= 0.0 && world.pairContactCount() > 0) out.contactAfter = true;
    if (out.factor >= 0.0 && world.time() > 1.2 * duration * out.factor + 1e-3) break;
  }
  return out;
}

TEST(Bonds, SingleBondBreaksAtCriterionInEachMode) {
  const double A = M_PI * kR * kR, I = 0.25 * M_PI * std::pow(kR, 4), J = 2.0 * I;
  for (BondLaw law : kLaws) {
    BondTypeDef t = bondType(law, 0.7);
    const std::string name = law == BondLaw::TimoshenkoBeam ? "Timoshenko" : "parallel";
    // Pulled: tension at F = sigma_t A.
    {
      BondTypeDef c = t;
      c.maxTensileStress = 1e6;
      const Break b = loadToFailure(law, c, Vec3(2.0 * 1e6 * A, 0, 0), Vec3::Zero());
      EXPECT_EQ(b.event.mode, BondBreakMode::Tension) << name;
      EXPECT_NEAR(b.factor * 2.0, 1.0, 0.01) << name << " pull";
    }
    // Pushed: compression at F = sigma_c A; afterwards the spheres meet by contact.
    {
      BondTypeDef c = t;
      c.maxCompressiveStress = 1e6;
      const Break b = loadToFailure(law, c, Vec3(-2.0 * 1e6 * A, 0, 0), Vec3::Zero());
      EXPECT_EQ(b.event.mode, BondBreakMode::Compression) << name;
      EXPECT_NEAR(b.factor * 2.0, 1.0, 0.01) << name << " push";
      EXPECT_TRUE(b.contactAfter) << name << ": no contact after the compressive break";
    }
    // Twisted: shear at T = tau J / r_b.
    {
      BondTypeDef c = t;
      c.maxShearStress = 1e6;
      const Break b = loadToFailure(law, c, Vec3::Zero(), Vec3(2.0 * 1e6 * J / kR, 0, 0));
      EXPECT_EQ(b.event.mode, BondBreakMode::Shear) << name;
      EXPECT_NEAR(b.factor * 2.0, 1.0, 0.01) << name << " twist";
    }
    // Bent by a pure moment: tension at M = sigma_t I / r_b (same at every section).
    {
      BondTypeDef c = t;
      c.maxTensileStress = 1e6;
      const Break b = loadToFailure(law, c, Vec3::Zero(), Vec3(0, 2.0 * 1e6 * I / kR, 0));
      EXPECT_EQ(b.event.mode, BondBreakMode::Tension) << name;
      EXPECT_NEAR(b.factor * 2.0, 1.0, 0.01) << name << " bend";
    }
    // Sheared by a transverse force (tension strength unlimited): shear at F = tau A.
    {
      BondTypeDef c = t;
      c.maxShearStress = 1e5;
      const Break b = loadToFailure(law, c, Vec3(0, 0, 2.0 * 1e5 * A), Vec3::Zero());
      EXPECT_EQ(b.event.mode, BondBreakMode::Shear) << name;
      EXPECT_NEAR(b.factor * 2.0, 1.0, 0.01) << name << " shear";
      EXPECT_GT(b.event.strainEnergy, 0.0);
      EXPECT_NEAR(b.event.position.x(), kR, 1e-4);
    }
  }
}

// The shear stress the break test takes (docs/bonds.md, "Breakage"): the transverse force over
// the area (the mean, the default), or the peak of a solid circular section, (4/3) |V| / A,
// which breaks the same bond at 3/4 of the force. The torque's part is the same in both.
TEST(Bonds, ShearStressConventionSetsTheTransverseBreakForce) {
  const double A = M_PI * kR * kR, J = 0.5 * M_PI * std::pow(kR, 4);
  for (BondLaw law : kLaws) {
    const std::string name = law == BondLaw::TimoshenkoBeam ? "Timoshenko" : "parallel";
    BondTypeDef t = bondType(law, 0.7);
    t.maxShearStress = 1e5;
    // Ramped to twice the mean rule's break force, so that the ramp's factor at the break is
    // the fraction of it: 0.5 (mean) and 0.375 (solid section's peak).
    const Break mean = loadToFailure(law, t, Vec3(0, 0, 2.0 * 1e5 * A), Vec3::Zero());
    t.shearStress = BondShearStress::SolidSectionPeak;
    const Break peak = loadToFailure(law, t, Vec3(0, 0, 2.0 * 1e5 * A), Vec3::Zero());
    EXPECT_EQ(mean.event.mode, BondBreakMode::Shear) << name;
    EXPECT_EQ(peak.event.mode, BondBreakMode::Shear) << name;
    EXPECT_NEAR(mean.factor * 2.0, 1.0, 0.01) << name << ": V = tau A";
    EXPECT_NEAR(peak.factor * 2.0, 0.75, 0.0075) << name << ": V = 3/4 tau A";
    // Twisted: T = tau J / r_b under either rule.
    const Break twist = loadToFailure(law, t, Vec3::Zero(), Vec3(2.0 * 1e5 * J / kR, 0, 0));
    EXPECT_EQ(twist.event.mode, BondBreakMode::Shear) << name;
    EXPECT_NEAR(twist.factor * 2.0, 1.0, 0.01) << name << " twist";
  }
}

TEST(Bonds, StrengthsDrawnWithCoVFromSeed) {
  std::vector<Vec3> line;
  for (int i = 0; i < 2001; ++i) line.push_back(Vec3(2 * kR * i, 0, 0));
  BondTypeDef t = bondType(BondLaw::TimoshenkoBeam);
  t.maxTensileStress = 2e6;
  t.maxCompressiveStress = 3e6;
  t.maxShearStress = 1e6;
  t.strengthCoV = 0.2;
  WorldDef def = spheresDef(line, t);
  def.bondSeed = 42;
  World a(def), b(def);
  def.bondSeed = 43;
  World c(def);
  ASSERT_EQ(a.bondCount(), 2000);
  double sum = 0.0, sum2 = 0.0, cross = 0.0;
  bool differ = false;
  for (int k = 0; k < a.bondCount(); ++k) {
    const double x = a.bondInfo(k).tensileStrength / 2e6, y = a.bondInfo(k).shearStrength / 1e6;
    EXPECT_GT(x, 0.0);
    EXPECT_EQ(a.bondInfo(k).tensileStrength, b.bondInfo(k).tensileStrength);  // same seed
    differ |= a.bondInfo(k).tensileStrength != c.bondInfo(k).tensileStrength;
    sum += x;
    sum2 += x * x;
    cross += (x - 1.0) * (y - 1.0);
  }
  const double n = a.bondCount(), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 4.0 * 0.2 / std::sqrt(n));   // 4 standard errors
  EXPECT_NEAR(sd, 0.2, 4.0 * 0.2 / std::sqrt(2.0 * n));
  EXPECT_LT(std::abs(cross / n) / (0.2 * 0.2), 4.0 / std::sqrt(n));  // independent strengths
  EXPECT_TRUE(differ);
}

TEST(Bonds, EnergyTermsBalance) {
  // Three bonded spheres set vibrating: without damping kinetic + bond strain energy is
  // constant; with damping the dissipated term closes the balance.
  for (BondLaw law : kLaws) {
    for (double damping : {0.0, 0.3}) {
      // dt well below the bonds' limit: the damping force uses the mid-step velocity, so the
      // dissipation ledger is exact only as dt omega -> 0 (error ~ dt omega_max).
      WorldDef def = spheresDef({Vec3::Zero(), Vec3(2 * kR, 0, 0), Vec3(4 * kR, 0, 0)}, bondType(law, damping));
      def.timeStep = 1e-7;
      World world(def);
      world.setParticleVelocity(2, Vec3(0.01, 0.02, -0.01), Vec3(1.0, -2.0, 3.0));
      world.setParticleVelocity(0, Vec3(-0.01, 0.0, 0.01), Vec3(0.0, 1.0, 0.0));
      auto total = [&world]() {
        const EnergyTerms e = world.energy();
        return e.kineticTranslational + e.kineticRotational + e.bondElastic + e.dissipatedBondDamping;
      };
      const double e0 = total();
      double worst = 0.0;
      for (int step = 0; step < 50000; ++step) {
        ASSERT_EQ(world.step(), kStepOk);
        worst = std::max(worst, std::abs(total() - e0));
      }
      EXPECT_LT(worst, (damping > 0.0 ? 5e-3 : 1e-4) * e0) << "law " << static_cast<int>(law) << " zeta " << damping;
      if (damping > 0.0) {
        EXPECT_GT(world.energy().dissipatedBondDamping, 0.2 * e0);
      }
    }
  }
}

TEST(Bonds, ClumpBondsThroughTouchingSphere) {
  // Two two-sphere clumps end to end: the bond joins the facing spheres, L = 2 r, and its
  // moment arms run from each clump's centre of mass.
  const double r = 2.5e-3, s = r;
  WorldDef def;
  def.materials.push_back(MaterialDef{"bark", 2650.0, 2.5e8, 0.25});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"P1", {SphereDef{Vec3(-0.5 * s, 0, 0), r}, SphereDef{Vec3(0.5 * s, 0, 0), r}}, 0});
  def.particles.push_back(ParticleDef{0, Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(s + 2 * r, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.bondTypes.push_back(bondType(BondLaw::TimoshenkoBeam));
  def.bondTypeRules.push_back(BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.gravity.setZero();
  def.timeStep = 1e-7;
  World world(def);
  ASSERT_EQ(world.bondCount(), 1);
  const BondInfo info = world.bondInfo(0);
  EXPECT_EQ(info.sphereA, 1);
  EXPECT_EQ(info.sphereB, 2);
  EXPECT_NEAR(info.restLength, 2 * r, 1e-15);
  // A transverse pull on clump B: the torque on A about its COM includes the arm s/2 + L.
  world.setParticleLoad(1, Vec3(0, 0, 1.0), Vec3::Zero());
  for (int i = 0; i < 50; ++i) world.step();
  const BondLoads& L = world.bondLoads()[0];
  const Vec3 m = L.torqueOnA + L.torqueOnB + (world.positions()[0] - world.positions()[1]).cross(L.forceOnA);
  EXPECT_LT(m.norm(), 1e-12 * (L.torqueOnA.norm() + 1e-30) + 1e-18);
  EXPECT_GT(L.forceOnB.norm(), 0.0);
}

TEST(Bonds, TimeStepAboveBondLimitIsRefused) {
  WorldDef def = spheresDef({Vec3::Zero(), Vec3(2 * kR, 0, 0)}, bondType(BondLaw::TimoshenkoBeam));
  def.expectedImpactSpeed = 1e-3;  // the Hertz limit far above: the bonds' limit refuses dt
  def.timeStep = 1e-5;
  try {
    World world(def);
    FAIL() << "expected DefinitionError";
  } catch (const DefinitionError& e) {
    const std::string m = e.what();
    std::printf("%s\n", m.c_str());
    EXPECT_NE(m.find("world: timeStep = 1e-05 s: must be <= 0.5 x the bonds' critical time step"), std::string::npos) << m;
    EXPECT_NE(m.find("type 'test'"), std::string::npos) << m;
  }
}

TEST(Bonds, InvalidBondDefsAreNamed) {
  WorldDef def = spheresDef({Vec3::Zero(), Vec3(2 * kR, 0, 0)}, bondType(BondLaw::TimoshenkoBeam));
  def.bondTypes[0].youngsModulus = -1.0;
  def.bondTypes[0].strengthCoV = -0.1;
  def.bonds.push_back(BondDef{0, 5, -1, -1, -1});
  try {
    World world(def);
    FAIL() << "expected DefinitionError";
  } catch (const DefinitionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bondTypes[0] 'test': youngsModulus = -1: must be finite and > 0 Pa"), std::string::npos) << m;
    EXPECT_NE(m.find("bondTypes[0] 'test': strengthCoV = -0.1: must be finite and >= 0"), std::string::npos) << m;
    EXPECT_NE(m.find("bonds[0]: particleB = 5: must name one of the particles"), std::string::npos) << m;
  }
  // A bond between templates without a rule and without a type.
  WorldDef untyped = spheresDef({Vec3::Zero(), Vec3(2 * kR, 0, 0)}, bondType(BondLaw::TimoshenkoBeam));
  untyped.bondTypeRules.clear();
  untyped.bonds.push_back(BondDef{0, 1, -1, -1, -1});
  EXPECT_THROW(World w(untyped), DefinitionError);
}

}  // namespace
}  // namespace dem
