// Sphere trees over triangle meshes and the exact distances they prune (apps/mesh_distance.h).
#include "apps/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace app {
namespace {

using Vec3 = Eigen::Vector3d;
// Triangles per leaf: few enough that a leaf's sphere is tight, enough that the tree is shallow.
constexpr int kLeafSize = 4;

// Closest points of segments p1q1 and p2q2 (Ericson, Real-Time Collision Detection, 5.1.9).
double segmentDistance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, Vec3& c1, Vec3& c2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
  return (c1 - c2).norm();
}

// Where segment pq crosses triangle abc (Moller-Trumbore), if it does.
bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& at) {
  const Vec3 dir = q - p, e1 = b - a, e2 = c - a, h = dir.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) <= 1e-300) return false;  // parallel: the edge-edge distances cover it
  const Vec3 s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 k = s.cross(e1);
  const double v = dir.dot(k) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(k) / det;
  if (t < 0.0 || t > 1.0) return false;
  at = p + t * dir;
  return true;
}

}  // namespace

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double triangleDistance(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, Vec3& onP, Vec3& onQ) {
  // Crossing triangles: an edge of one pierces the other (coplanar overlaps show as edge-edge
  // or vertex-face distances of 0 below).
  for (int i = 0; i < 3; ++i) {
    Vec3 at;
    if (segmentCrossesTriangle(p[static_cast<size_t>(i)], p[static_cast<size_t>((i + 1) % 3)], q[0], q[1], q[2], at) ||
        segmentCrossesTriangle(q[static_cast<size_t>(i)], q[static_cast<size_t>((i + 1) % 3)], p[0], p[1], p[2], at)) {
      onP = onQ = at;
      return 0.0;
    }
  }
  // Apart: the closest pair is an edge pair or a vertex and the other's face.
  double best = std::numeric_limits<double>::infinity();
  Vec3 c1, c2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = segmentDistance(p[static_cast<size_t>(i)], p[static_cast<size_t>((i + 1) % 3)],
                                       q[static_cast<size_t>(j)], q[static_cast<size_t>((j + 1) % 3)], c1, c2);
      if (d < best) {
        best = d;
        onP = c1;
        onQ = c2;
      }
    }
  for (int i = 0; i < 3; ++i) {
    const Vec3 cq = closestPointOnTriangle(p[static_cast<size_t>(i)], q[0], q[1], q[2]);
    const double dq = (cq - p[static_cast<size_t>(i)]).norm();
    if (dq < best) {
      best = dq;
      onP = p[static_cast<size_t>(i)];
      onQ = cq;
    }
    const Vec3 cp = closestPointOnTriangle(q[static_cast<size_t>(i)], p[0], p[1], p[2]);
    const double dp = (cp - q[static_cast<size_t>(i)]).norm();
    if (dp < best) {
      best = dp;
      onP = cp;
      onQ = q[static_cast<size_t>(i)];
    }
  }
  return best;
}

MeshProximity::MeshProximity(const machine::TriangleMesh& mesh) : m_mesh(mesh) {
  m_closed = !m_mesh.triangles.empty() && machine::analyzeTopology(m_mesh).closed;
  const int n = static_cast<int>(m_mesh.triangles.size());
  if (n == 0) return;
  std::vector<Vec3> centroids;
  centroids.reserve(static_cast<size_t>(n));
  for (const auto& t : m_mesh.triangles)
    centroids.push_back((m_mesh.vertices[static_cast<size_t>(t[0])] + m_mesh.vertices[static_cast<size_t>(t[1])] +
                         m_mesh.vertices[static_cast<size_t>(t[2])]) / 3.0);
  m_order.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) m_order[static_cast<size_t>(i)] = i;
  m_nodes.reserve(static_cast<size_t>(2 * n / kLeafSize + 2));
  build(0, n, centroids);
}

// Builds the node over order()[begin, end): split at the median centroid along the longest side
// of the centroids' box; returns the node's index.
int MeshProximity::build(int begin, int end, std::vector<Vec3>& centroids) {
  const int index = static_cast<int>(m_nodes.size());
  m_nodes.emplace_back();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 clo = lo, chi = hi;
  for (int k = begin; k < end; ++k) {
    const int t = m_order[static_cast<size_t>(k)];
    for (int v : m_mesh.triangles[static_cast<size_t>(t)]) {
      lo = lo.cwiseMin(m_mesh.vertices[static_cast<size_t>(v)]);
      hi = hi.cwiseMax(m_mesh.vertices[static_cast<size_t>(v)]);
    }
    clo = clo.cwiseMin(centroids[static_cast<size_t>(t)]);
    chi = chi.cwiseMax(centroids[static_cast<size_t>(t)]);
  }
  const Vec3 center = 0.5 * (lo + hi);
  double radius = 0.0;
  for (int k = begin; k < end; ++k)
    for (int v : m_mesh.triangles[static_cast<size_t>(m_order[static_cast<size_t>(k)])])
      radius = std::max(radius, (m_mesh.vertices[static_cast<size_t>(v)] - center).norm());
  m_nodes[static_cast<size_t>(index)].center = center;
  m_nodes[static_cast<size_t>(index)].radius = radius;
  if (end - begin <= kLeafSize) {
    m_nodes[static_cast<size_t>(index)].first = begin;
    m_nodes[static_cast<size_t>(index)].count = end - begin;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(m_order.begin() + begin, m_order.begin() + mid, m_order.begin() + end,
                   [&](int a, int b) { return centroids[static_cast<size_t>(a)][axis] < centroids[static_cast<size_t>(b)][axis]; });
  build(begin, mid, centroids);
  const int right = build(mid, end, centroids);
  m_nodes[static_cast<size_t>(index)].right = right;
  return index;
}

PointMeshDistance distanceToSurface(const MeshProximity& mesh, const Eigen::Isometry3d& pose, const Vec3& point,
                                    double cutoff) {
  PointMeshDistance out;
  const auto& nodes = mesh.nodes();
  if (nodes.empty()) return out;
  const machine::TriangleMesh& m = mesh.mesh();
  const Vec3 p = pose.inverse() * point;
  double best = cutoff;
  Vec3 bestPoint = Vec3::Zero();
  bool found = false;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const MeshProximity::Node& n = nodes[static_cast<size_t>(i)];
    if ((n.center - p).norm() - n.radius > best) continue;
    if (n.count > 0) {
      for (int k = n.first; k < n.first + n.count; ++k) {
        const auto& t = m.triangles[static_cast<size_t>(mesh.order()[static_cast<size_t>(k)])];
        const Vec3 c = closestPointOnTriangle(p, m.vertices[static_cast<size_t>(t[0])], m.vertices[static_cast<size_t>(t[1])],
                                              m.vertices[static_cast<size_t>(t[2])]);
        const double d = (c - p).norm();
        if (d <= best) {
          best = d;
          bestPoint = c;
          found = true;
        }
      }
      continue;
    }
    // The nearer child last, so that it is searched first.
    const int left = i + 1, right = n.right;
    const double dl = (nodes[static_cast<size_t>(left)].center - p).norm() - nodes[static_cast<size_t>(left)].radius;
    const double dr = (nodes[static_cast<size_t>(right)].center - p).norm() - nodes[static_cast<size_t>(right)].radius;
    if (dl < dr) {
      stack.push_back(right);
      stack.push_back(left);
    } else {
      stack.push_back(left);
      stack.push_back(right);
    }
  }
  if (found) {
    out.distance = best;
    out.closest = pose * bestPoint;
  }
  return out;
}

namespace {

// Crossings of the half-line from p along dir with the mesh (part frame).
int crossings(const MeshProximity& mesh, const Vec3& p, const Vec3& dir) {
  const auto& nodes = mesh.nodes();
  const machine::TriangleMesh& m = mesh.mesh();
  int count = 0;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const MeshProximity::Node& n = nodes[static_cast<size_t>(i)];
    const Vec3 v = n.center - p;
    const double along = std::max(0.0, v.dot(dir));
    if ((v - along * dir).norm() > n.radius) continue;
    if (n.count == 0) {
      stack.push_back(i + 1);
      stack.push_back(n.right);
      continue;
    }
    for (int k = n.first; k < n.first + n.count; ++k) {
      const auto& t = m.triangles[static_cast<size_t>(mesh.order()[static_cast<size_t>(k)])];
      const Vec3 &a = m.vertices[static_cast<size_t>(t[0])], &b = m.vertices[static_cast<size_t>(t[1])],
                 &c = m.vertices[static_cast<size_t>(t[2])];
      const Vec3 e1 = b - a, e2 = c - a, h = dir.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-300) continue;
      const Vec3 s = p - a;
      const double u = s.dot(h) / det;
      if (u < 0.0 || u > 1.0) continue;
      const Vec3 q = s.cross(e1);
      const double w = dir.dot(q) / det;
      if (w < 0.0 || u + w > 1.0) continue;
      if (e2.dot(q) / det > 0.0) ++count;
    }
  }
  return count;
}

}  // namespace

bool insideMesh(const MeshProximity& mesh, const Eigen::Isometry3d& pose, const Vec3& point) {
  if (!mesh.closed() || mesh.nodes().empty()) return false;
  const Vec3 p = pose.inverse() * point;
  // Outside the root's bounding sphere: outside the mesh (the cheap answer for most points).
  if ((p - mesh.nodes().front().center).norm() > mesh.nodes().front().radius) return false;
  // Directions no drawn face is likely to be parallel to.
  static const Vec3 kDirections[3] = {Vec3(1.0, 0.3141592, 0.2718281).normalized(),
                                      Vec3(-0.1732050, 1.0, 0.4142135).normalized(),
                                      Vec3(0.2236067, -0.5772156, 1.0).normalized()};
  int votes = 0;
  for (const Vec3& d : kDirections) votes += crossings(mesh, p, d) % 2;
  return votes >= 2;
}

MeshClearance clearanceBetween(const MeshProximity& a, const Eigen::Isometry3d& poseA, const MeshProximity& b,
                               const Eigen::Isometry3d& poseB, double cutoff) {
  MeshClearance out;
  const auto& na = a.nodes();
  const auto& nb = b.nodes();
  if (na.empty() || nb.empty()) return out;
  // Everything in A's part frame.
  const Eigen::Isometry3d bInA = poseA.inverse() * poseB;
  const machine::TriangleMesh& ma = a.mesh();
  const machine::TriangleMesh& mb = b.mesh();
  std::vector<Vec3> vb;
  vb.reserve(mb.vertices.size());
  for (const Vec3& v : mb.vertices) vb.push_back(bInA * v);
  auto centerB = [&](int j) { return Vec3(bInA * nb[static_cast<size_t>(j)].center); };
  auto bound = [&](int i, int j) {
    return (na[static_cast<size_t>(i)].center - centerB(j)).norm() - na[static_cast<size_t>(i)].radius -
           nb[static_cast<size_t>(j)].radius;
  };
  double best = cutoff;
  bool found = false;
  Vec3 bestA = Vec3::Zero(), bestB = Vec3::Zero();
  std::vector<std::pair<int, int>> stack{{0, 0}};
  while (!stack.empty() && !(found && best == 0.0)) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (bound(i, j) > best) continue;
    const MeshProximity::Node& x = na[static_cast<size_t>(i)];
    const MeshProximity::Node& y = nb[static_cast<size_t>(j)];
    if (x.count > 0 && y.count > 0) {
      for (int k = x.first; k < x.first + x.count; ++k) {
        const auto& ta = ma.triangles[static_cast<size_t>(a.order()[static_cast<size_t>(k)])];
        const std::array<Vec3, 3> p{ma.vertices[static_cast<size_t>(ta[0])], ma.vertices[static_cast<size_t>(ta[1])],
                                    ma.vertices[static_cast<size_t>(ta[2])]};
        for (int l = y.first; l < y.first + y.count; ++l) {
          const auto& tb = mb.triangles[static_cast<size_t>(b.order()[static_cast<size_t>(l)])];
          const std::array<Vec3, 3> q{vb[static_cast<size_t>(tb[0])], vb[static_cast<size_t>(tb[1])],
                                      vb[static_cast<size_t>(tb[2])]};
          Vec3 cp, cq;
          const double d = triangleDistance(p, q, cp, cq);
          if (d <= best) {
            best = d;
            bestA = cp;
            bestB = cq;
            found = true;
          }
        }
      }
      continue;
    }
    // Split the larger node (a leaf is never split).
    const bool splitA = y.count > 0 || (x.count == 0 && x.radius >= y.radius);
    std::pair<int, int> c1, c2;
    if (splitA) {
      c1 = {i + 1, j};
      c2 = {x.right, j};
    } else {
      c1 = {i, j + 1};
      c2 = {i, y.right};
    }
    // The pair with the smaller bound last: searched first.
    if (bound(c1.first, c1.second) < bound(c2.first, c2.second)) std::swap(c1, c2);
    stack.push_back(c1);
    stack.push_back(c2);
  }
  if (found) {
    out.distance = best;
    out.overlapping = best == 0.0;
    out.onA = poseA * bestA;
    out.onB = poseA * bestB;
  }
  // Apart surfaces, yet one mesh may hold the other whole: then any vertex of it is inside.
  if (!out.overlapping && bound(0, 0) < 0.0) {
    const Vec3 vertexA = poseA * ma.vertices.front();
    const Vec3 vertexB = poseA * vb.front();
    if (insideMesh(b, poseB, vertexA) || insideMesh(a, poseA, vertexB)) {
      out.overlapping = true;
      out.distance = 0.0;
      out.onA = vertexA;
      out.onB = vertexB;
    }
  }
  return out;
}

}  // namespace app
