// Distances between rigid triangle meshes and from points to them, at any pose: what the set-up
// check (apps/setup_check.h) measures clearances and overlaps with.
//
// Each mesh gets a tree of bounding spheres over its triangles, built once in the mesh's own
// (part) frame; spheres do not change under rotation, so a query at any pose transforms only the
// sphere centres it visits. Distances are exact (point-triangle and triangle-triangle closest
// points), the tree only prunes pairs that cannot be nearer than the best found so far.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "machine/mesh_import.h"

namespace app {

/// A mesh prepared for proximity queries. Holds a copy of the mesh (unit: m, part frame).
class MeshProximity {
 public:
  explicit MeshProximity(const machine::TriangleMesh& mesh);

  const machine::TriangleMesh& mesh() const { return m_mesh; }
  /// Every edge shared by exactly two triangles: inside and outside are defined.
  bool closed() const { return m_closed; }
  /// A node of the tree, stored depth first: an inner node's left child follows it.
  struct Node {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< (unit: m, part frame)
    double radius = 0.0;  ///< every vertex of the node's triangles lies within it (unit: m)
    int first = 0;        ///< leaf: first index into order()
    int count = 0;        ///< leaf: number of triangles (> 0); inner node: 0
    int right = -1;       ///< inner node: index of the right child
  };
  const std::vector<Node>& nodes() const { return m_nodes; }
  /// Triangle indices in the order the leaves refer to.
  const std::vector<int>& order() const { return m_order; }

 private:
  int build(int begin, int end, std::vector<Eigen::Vector3d>& centroids);
  machine::TriangleMesh m_mesh;
  std::vector<Node> m_nodes;
  std::vector<int> m_order;
  bool m_closed = false;
};

/// Closest point of a mesh to a point.
struct PointMeshDistance {
  double distance = std::numeric_limits<double>::infinity();  ///< (unit: m); infinity: beyond the cutoff
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();          ///< on the mesh (unit: m, world)
};

/// Distance from `point` (world) to the surface of `mesh` placed at `pose` (part frame ->
/// world). Looks no farther than `cutoff` (unit: m).
PointMeshDistance distanceToSurface(const MeshProximity& mesh, const Eigen::Isometry3d& pose,
                                    const Eigen::Vector3d& point,
                                    double cutoff = std::numeric_limits<double>::infinity());

/// True when `point` (world) lies inside the closed `mesh` at `pose`: the parity of the crossings
/// of three rays in fixed directions, by majority (a ray that grazes an edge is outvoted).
/// False for a mesh that is not closed.
bool insideMesh(const MeshProximity& mesh, const Eigen::Isometry3d& pose, const Eigen::Vector3d& point);

/// Clearance between two meshes.
struct MeshClearance {
  /// Smallest distance between the two surfaces (unit: m); 0 when they touch, cross, or one
  /// lies inside the other; infinity when beyond the cutoff.
  double distance = std::numeric_limits<double>::infinity();
  /// The surfaces cross or one mesh lies inside the other (closed meshes only).
  bool overlapping = false;
  Eigen::Vector3d onA = Eigen::Vector3d::Zero();  ///< closest point on A (unit: m, world)
  Eigen::Vector3d onB = Eigen::Vector3d::Zero();  ///< closest point on B (unit: m, world)
};

/// Clearance between mesh `a` at `poseA` and mesh `b` at `poseB` (triangle-triangle distances,
/// the sphere trees pruning); looks no farther than `cutoff` (unit: m).
MeshClearance clearanceBetween(const MeshProximity& a, const Eigen::Isometry3d& poseA, const MeshProximity& b,
                               const Eigen::Isometry3d& poseB,
                               double cutoff = std::numeric_limits<double>::infinity());

/// Closest points of two triangles (p0 p1 p2) and (q0 q1 q2): returns the distance (unit: as
/// given), 0 when they cross; `onP`, `onQ` receive the closest points.
double triangleDistance(const std::array<Eigen::Vector3d, 3>& p, const std::array<Eigen::Vector3d, 3>& q,
                        Eigen::Vector3d& onP, Eigen::Vector3d& onQ);

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

}  // namespace app
