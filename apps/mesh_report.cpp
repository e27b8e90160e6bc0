// Mesh report for `agridem mesh`.
#include "apps/mesh_report.h"

#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "apps/input_file.h"
#include "machine/mesh_import.h"

namespace app {

std::string partDensityProblem(double density) {
  if (std::isfinite(density) && density >= kMinPartDensity && density <= kMaxPartDensity) return "";
  return "must be in [1, 1e5] kg/m^3 (lighter than air or over four times the densest metal: a slip of the unit "
         "or a digit)";
}

double surfaceArea(const machine::TriangleMesh& mesh) {
  double twiceArea = 0.0;
  for (const std::array<int, 3>& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<size_t>(t[2])];
    twiceArea += (b - a).cross(c - a).norm();
  }
  return 0.5 * twiceArea;
}

std::string describeMesh(const std::string& path, double unitToMetre, double density) {
  // The system's reason first: the importer cannot tell a missing file from a loop of links.
  if (const std::string reason = unreadableFileReason(path); !reason.empty())
    throw machine::MeshImportError(path + ": cannot read the file: " + reason);
  machine::MeshImportOptions opt;
  opt.unitToMetre = unitToMetre;
  machine::MeshImportReport r;
  const machine::TriangleMesh mesh = machine::importMesh(path, opt, &r);
  std::ostringstream out;
  const Eigen::Vector3d size = r.boundsMax - r.boundsMin;
  out << "file:           " << path << "\n";
  out << "unit:           " << unitToMetre << " m per file unit\n";
  out << "triangles:      " << r.triangleCount << " (read " << r.inputTriangleCount << ", degenerate removed "
      << r.degenerateTriangleCount << ")\n";
  out << "vertices:       " << r.vertexCount << " (read " << r.inputVertexCount << ", welded " << r.weldedVertexCount << ")\n";
  out << "size:           " << size.x() << " x " << size.y() << " x " << size.z() << " m\n";
  out << "bounds:         [" << r.boundsMin.x() << ", " << r.boundsMin.y() << ", " << r.boundsMin.z() << "] .. ["
      << r.boundsMax.x() << ", " << r.boundsMax.y() << ", " << r.boundsMax.z() << "] m\n";
  out << "surface area:   " << surfaceArea(mesh) << " m^2\n";
  out << "closed:         " << (r.closed ? "yes" : "no") << " (boundary edges " << r.boundaryEdgeCount
      << ", non-manifold edges " << r.nonManifoldEdgeCount << ")\n";
  if (r.closed) {
    out << "volume:         " << r.signedVolume << " m^3" << (r.signedVolume < 0 ? " (negative: triangles face inward)" : "") << "\n";
    try {
      const machine::MassProperties mp = machine::computeMassProperties(mesh, density);
      const Eigen::Matrix3d& I = mp.inertiaAboutCom;
      out << "density:        " << density << " kg/m^3\n";
      out << "mass:           " << mp.mass << " kg\n";
      out << "centre of mass: [" << mp.centerOfMass.x() << ", " << mp.centerOfMass.y() << ", " << mp.centerOfMass.z() << "] m\n";
      out << "inertia (COM):  [[" << I(0, 0) << ", " << I(0, 1) << ", " << I(0, 2) << "], [" << I(1, 0) << ", " << I(1, 1)
          << ", " << I(1, 2) << "], [" << I(2, 0) << ", " << I(2, 1) << ", " << I(2, 2) << "]] kg m^2\n";
    } catch (const std::exception& e) {
      out << "mass:           not computed: " << e.what() << "\n";
    }
  } else {
    out << "mass:           not computed: the mesh is not closed (a static or kinematic part is fine; a dynamic part "
           "needs a closed mesh or a given mass)\n";
  }
  if (r.warnings.empty()) out << "problems:       none\n";
  for (const std::string& w : r.warnings) out << "problem:        " << w << "\n";
  return out.str();
}

}  // namespace app
