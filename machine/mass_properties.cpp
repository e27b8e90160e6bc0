// computeMassProperties: volume integrals of a closed triangle mesh by the divergence theorem.
#include <cmath>

#include "machine/mesh_import.h"
#include "machine/mesh_internal.h"

namespace machine {

namespace {

// Eberly's subexpressions for one coordinate w of a triangle's corners (w0, w1, w2): the
// polynomials f1 = sum w, f2 = sum of degree 2, f3 = sum of degree 3 and g_i used by the
// second moments. Source: D. Eberly, "Polyhedral Mass Properties (Revisited)", 2002, eq. for
// "Subexpressions"; integrates Mirtich's (1996) face integrals in closed form.
struct Subexpressions {
  double f1, f2, f3, g0, g1, g2;
};

Subexpressions subexpressions(double w0, double w1, double w2) {
  const double temp0 = w0 + w1;
  const double f1 = temp0 + w2;
  const double temp1 = w0 * w0;
  const double temp2 = temp1 + w1 * temp0;
  const double f2 = temp2 + w2 * f1;
  const double f3 = w0 * temp1 + w1 * temp2 + w2 * f2;
  return {f1, f2, f3, f2 + w0 * (f1 + w0), f2 + w1 * (f1 + w1), f2 + w2 * (f1 + w2)};
}

}  // namespace

MassProperties computeMassProperties(const TriangleMesh& closedMesh, double density) {
  // Rules: a valid, closed mesh and a physical density.
  const std::string name = "mesh (" + std::to_string(closedMesh.triangles.size()) + " triangles)";
  if (!std::isfinite(density) || density <= 0.0) {
    throw MeshImportError(name + ": density = " + detail::numberText(density) +
                          " kg/m^3: must be finite and > 0");
  }
  validateMesh(closedMesh, name, /*requireClosed=*/true);

  // Integrate about a reference point inside the bounding box: terms stay small for a part
  // drawn far from its origin, and the result is shifted back at the end.
  Eigen::Vector3d lo = closedMesh.vertices.front();
  Eigen::Vector3d hi = lo;
  for (const Eigen::Vector3d& v : closedMesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d reference = 0.5 * (lo + hi);

  // integral[0]: volume; [1..3]: first moments x, y, z; [4..6]: x^2, y^2, z^2; [7..9]: xy, yz, zx.
  double integral[10] = {};
  for (const auto& t : closedMesh.triangles) {
    const Eigen::Vector3d p0 = closedMesh.vertices[static_cast<std::size_t>(t[0])] - reference;
    const Eigen::Vector3d p1 = closedMesh.vertices[static_cast<std::size_t>(t[1])] - reference;
    const Eigen::Vector3d p2 = closedMesh.vertices[static_cast<std::size_t>(t[2])] - reference;
    const Eigen::Vector3d d = (p1 - p0).cross(p2 - p0);  // twice the area times the normal
    const Subexpressions sx = subexpressions(p0.x(), p1.x(), p2.x());
    const Subexpressions sy = subexpressions(p0.y(), p1.y(), p2.y());
    const Subexpressions sz = subexpressions(p0.z(), p1.z(), p2.z());
    integral[0] += d.x() * sx.f1;
    integral[1] += d.x() * sx.f2;
    integral[2] += d.y() * sy.f2;
    integral[3] += d.z() * sz.f2;
    integral[4] += d.x() * sx.f3;
    integral[5] += d.y() * sy.f3;
    integral[6] += d.z() * sz.f3;
    integral[7] += d.x() * (p0.y() * sx.g0 + p1.y() * sx.g1 + p2.y() * sx.g2);
    integral[8] += d.y() * (p0.z() * sy.g0 + p1.z() * sy.g1 + p2.z() * sy.g2);
    integral[9] += d.z() * (p0.x() * sz.g0 + p1.x() * sz.g1 + p2.x() * sz.g2);
  }
  constexpr double kScale[10] = {1.0 / 6.0,   1.0 / 24.0,  1.0 / 24.0,  1.0 / 24.0, 1.0 / 60.0,
                                 1.0 / 60.0,  1.0 / 60.0,  1.0 / 120.0, 1.0 / 120.0, 1.0 / 120.0};
  for (int i = 0; i < 10; ++i) integral[i] *= kScale[i];

  // Volume must be positive: a closed mesh with inward triangles integrates to a negative one.
  const double volume = integral[0];
  if (!(volume > 0.0)) {
    throw MeshImportError(name + ": volume = " + detail::numberText(volume) +
                          " m^3: must be > 0 (triangles counter-clockwise seen from outside)");
  }

  // Centre of mass, then inertia about the reference point shifted to the centre of mass
  // (parallel-axis theorem), all per unit density, then scaled by the density.
  const Eigen::Vector3d com(integral[1] / volume, integral[2] / volume, integral[3] / volume);
  Eigen::Matrix3d inertia;
  const double ixx = integral[5] + integral[6] - volume * (com.y() * com.y() + com.z() * com.z());
  const double iyy = integral[4] + integral[6] - volume * (com.z() * com.z() + com.x() * com.x());
  const double izz = integral[4] + integral[5] - volume * (com.x() * com.x() + com.y() * com.y());
  const double ixy = -(integral[7] - volume * com.x() * com.y());
  const double iyz = -(integral[8] - volume * com.y() * com.z());
  const double izx = -(integral[9] - volume * com.z() * com.x());
  inertia << ixx, ixy, izx, ixy, iyy, iyz, izx, iyz, izz;

  MassProperties result;
  result.volume = volume;
  result.mass = density * volume;
  result.centerOfMass = com + reference;
  result.inertiaAboutCom = density * inertia;
  return result;
}

}  // namespace machine
