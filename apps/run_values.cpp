// Small conversions of the runner (apps/run_values.h).
#include "apps/run_values.h"

#include <cmath>
#include <cstdio>
#include <limits>

namespace app {

const std::vector<std::string> kEnergyTerms = {
    "particle_kinetic_translational", "particle_kinetic_rotational",   "particle_potential",
    "contact_normal_strain",          "contact_tangential_strain",     "bond_strain",
    "dissipated_normal_damping",      "dissipated_tangential_damping", "dissipated_friction",
    "dissipated_rolling_friction",    "dissipated_bond_damping",       "lost_bond_breakage",
    "carried_out_of_domain",          "work_by_walls",                 "body_kinetic",
    "body_potential",                 "drive_work",                    "contact_law_energy",
    "total"};

std::vector<double> ledgerValues(const coupling::EnergyLedger& l) {
  return {l.particleKineticTranslational, l.particleKineticRotational, l.particlePotential,
          l.contactNormalStrain, l.contactTangentialStrain, l.bondStrain,
          l.dissipatedNormalDamping, l.dissipatedTangentialDamping, l.dissipatedFriction,
          l.dissipatedRollingFriction, l.dissipatedBondDamping, l.lostBondBreakage,
          l.carriedOutOfDomain, l.workByWalls, l.bodyKinetic, l.bodyPotential, l.driveWork,
          l.contactLawEnergy, l.total};
}

std::string motionName(machine::MotionType m) {
  switch (m) {
    case machine::MotionType::Static: return "static";
    case machine::MotionType::Kinematic: return "kinematic";
    case machine::MotionType::Dynamic: return "dynamic";
  }
  return "";
}

constexpr double kLongestDuration = 999999.0 * 3600.0;  // (unit: s)

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--:--";
  // A rate near zero gives times no integer holds (and no one waits for): said, not converted.
  if (seconds >= kLongestDuration) return "> 999999 h";
  const long long s = static_cast<long long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

double valueAt(const std::vector<std::vector<double>>& curve, double target) {
  for (size_t i = 1; i < curve.size(); ++i) {
    const double x0 = curve[i - 1][0], x1 = curve[i][0];
    if ((x0 - target) * (x1 - target) <= 0.0 && x1 != x0) {
      const double f = (target - x0) / (x1 - x0);
      return curve[i - 1][1] + f * (curve[i][1] - curve[i - 1][1]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace app
