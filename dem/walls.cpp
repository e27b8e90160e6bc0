// Rigid triangle-mesh walls: vertex update from the pose, sphere-triangle narrowphase with
// one contact per touched feature, and the reactions summed per wall.
//
// One contact, not two or three, on a shared edge or vertex: a sphere whose centre lies over
// the shared edge of two flat neighbours is equally close to both triangles, and each would
// report a contact. The triangles of a wall are welded (shared vertex indices, edge ids), and
// each candidate is classified by the feature of its closest point (face, edge, vertex).
// Edges between coplanar triangles, and vertices where only such edges meet, are "flat"
// (dem/validate.cpp, kFlatAngle): a closest point on a flat feature is a contact with the
// plane of the triangle (normal = face normal) when the centre projects onto that feature, and
// no contact otherwise (a face of the region, or an active edge at its border, is then closer).
// Then, per sphere and wall: (1) an edge contact is dropped when a
// triangle that has this edge touches the sphere with its face; (2) a vertex contact is
// dropped when a triangle that has this vertex touches it with its face or an edge; (3) of
// face contacts with the same normal (within 2 kFlatAngle) the deepest is kept; (4) of
// contacts at the same closest point (both triangles of a convex edge report it) one is kept.
// Concave corners (a box's floor and side) keep both face contacts, as they should.
//
// Tangential history: a wall contact inherits the spring of last step's contact of the same
// sphere and wall whose normal is closest (within 60 degrees), so a sphere rolling from one
// triangle to the next keeps its spring.
#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/validate.h"
#include "dem/parallel.h"
#include "dem/wall_mass.h"
#include "dem/world_state.h"

namespace dem {

namespace {

/// Closest point of p on triangle (a, b, c), with the feature it lies on (Ericson,
/// Real-Time Collision Detection, 5.1.5). local: 0..2 vertex a, b, c; 0..2 edge ab, bc, ca.
AGRIDEM_ALWAYS_INLINE Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                                  Feature& feature, int& local) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) { feature = Feature::Vertex; local = 0; return a; }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) { feature = Feature::Vertex; local = 1; return b; }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    feature = Feature::Edge; local = 0;
    return a + (d1 / (d1 - d3)) * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) { feature = Feature::Vertex; local = 2; return c; }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    feature = Feature::Edge; local = 2;
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    feature = Feature::Edge; local = 1;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  feature = Feature::Face; local = 0;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// The touched feature of `triangle` (or the plane) closest to p. With resolveFlat, a hit on
/// a flat edge or vertex becomes a plane contact or no contact (file comment); without, it
/// is the plain geometric closest point (for the broadphase).
AGRIDEM_ALWAYS_INLINE FeatureHit hitFeature(const WallState& wall, int wallIndex, int triangle, const Vec3& p,
                                            bool resolveFlat) {
  FeatureHit hit;
  hit.wall = wallIndex;
  hit.triangle = triangle;
  if (triangle < 0) {
    const double h = (p - wall.planePoint).dot(wall.planeNormal);
    hit.closest = p - h * wall.planeNormal;
    hit.distance2 = h * h;
    return hit;
  }
  const auto& tri = wall.triangles[triangle];
  int local = 0;
  hit.closest = closestPointOnTriangle(p, wall.vertices[tri[0]], wall.vertices[tri[1]], wall.vertices[tri[2]],
                                       hit.feature, local);
  if (hit.feature == Feature::Edge) hit.featureId = wall.triangleEdges[triangle][local];
  if (hit.feature == Feature::Vertex) hit.featureId = tri[local];
  const bool flat = resolveFlat && ((hit.feature == Feature::Edge && !wall.edgeActive[hit.featureId]) ||
                    (hit.feature == Feature::Vertex && !wall.vertexActive[hit.featureId]));
  if (flat) {
    // Inside a flat region: the contact is with the plane of this triangle if the centre
    // projects onto this very feature (within the tilt that kFlatAngle allows). Otherwise a
    // face of the region, or an active edge at its border, is closer, and this hit is not a
    // contact (a triangle of a fan around a vertex would otherwise add a tilted one).
    const Vec3& n = wall.faceNormals[triangle];
    const double h = (p - hit.closest).dot(n);
    const Vec3 projected = p - h * n;
    const double tolerance = 2.0 * kFlatAngle * std::abs(h) + 1e-9 * std::abs(h) + 1e-15;
    if ((projected - hit.closest).squaredNorm() > tolerance * tolerance) {
      hit.distance2 = std::numeric_limits<double>::infinity();
      hit.kept = false;
      return hit;
    }
    hit.closest = projected;
    hit.feature = Feature::Face;
    hit.featureId = -1;
    hit.distance2 = h * h;
    return hit;
  }
  hit.distance2 = (p - hit.closest).squaredNorm();
  return hit;
}

/// The wall stage's narrowphase of one candidate: its hit (flat features resolved) appended to
/// `hits` if it touches, distance^2 < radius2. Out of line and built for the baseline only (the
/// wall stage's x86-64-v3 clone calls it), as hitFeature was: no FMA can then enter the closest
/// point, whose bits are those of the broadphase's wallFeatureDistanceSquared; with hitFeature
/// and the closest point inlined here, the candidate costs one call instead of two and no copy
/// of a miss.
[[gnu::noinline]] void addTouchingFeature(const WallState& wall, int wallIndex, int triangle, const Vec3& p,
                                          double radius2, std::vector<FeatureHit>& hits) {
  const FeatureHit hit = hitFeature(wall, wallIndex, triangle, p, true);
  if (hit.distance2 < radius2) hits.push_back(hit);
}

bool triangleHasEdge(const WallState& wall, int triangle, int edgeId) {
  const auto& e = wall.triangleEdges[triangle];
  return e[0] == edgeId || e[1] == edgeId || e[2] == edgeId;
}
bool triangleHasVertex(const WallState& wall, int triangle, int vertex) {
  const auto& t = wall.triangles[triangle];
  return t[0] == vertex || t[1] == vertex || t[2] == vertex;
}

// Rules (1)-(4) of the file comment, on the touching features of one sphere (all walls).
void dropDuplicateFeatures(const WorldState& s, std::vector<FeatureHit>& hits, const Vec3& centre, double radius) {
  for (FeatureHit& h : hits) {
    if (h.feature == Feature::Face) continue;
    const WallState& wall = s.walls[h.wall];
    for (const FeatureHit& o : hits) {
      if (&o == &h || o.wall != h.wall || o.triangle < 0) continue;
      if (h.feature == Feature::Edge && o.feature == Feature::Face && triangleHasEdge(wall, o.triangle, h.featureId)) {
        h.kept = false;
      }
      if (h.feature == Feature::Vertex && o.feature != Feature::Vertex && triangleHasVertex(wall, o.triangle, h.featureId)) {
        h.kept = false;
      }
    }
  }
  const double samePoint2 = 1e-16 * radius * radius;  // 1e-8 r apart
  const double cosSameNormal = std::cos(2.0 * kFlatAngle);
  for (size_t a = 0; a < hits.size(); ++a) {
    for (size_t b = a + 1; b < hits.size() && hits[a].kept; ++b) {
      FeatureHit& ha = hits[a];
      FeatureHit& hb = hits[b];
      if (!hb.kept || hb.wall != ha.wall) continue;
      bool same = (hb.closest - ha.closest).squaredNorm() <= samePoint2;
      if (!same && ha.feature == Feature::Face && hb.feature == Feature::Face) {
        const Vec3 na = (centre - ha.closest).normalized(), nb = (centre - hb.closest).normalized();
        same = na.dot(nb) > cosSameNormal;
      }
      if (!same) continue;
      // Keep the deeper of the two (the closer closest point).
      if (hb.distance2 < ha.distance2) {
        ha.kept = false;
      } else {
        hb.kept = false;
      }
    }
  }
}

}  // namespace

double wallFeatureDistanceSquared(const WallState& wall, int triangle, const Vec3& p, Vec3* closest) {
  const FeatureHit hit = hitFeature(wall, 0, triangle, p, false);
  if (closest) *closest = hit.closest;
  return hit.distance2;
}

void turnAllFaceNormals(WallState& w) {
  if (!w.faceNormalsPartial) return;
  const Mat3 r = w.faceNormalsRotation.toRotationMatrix();
  for (size_t t = 0; t < w.triangles.size(); ++t) w.faceNormals[t] = r * w.localFaceNormals[t];
  w.faceNormalsPartial = false;
}

void updateWallVertices(WorldState& s) {
  for (WallState& w : s.walls) {
    if (!w.poseChanged) continue;
    if (w.isPlane) {
      w.planePoint = w.pose.apply(w.localPlanePoint);
      w.planeNormal = (w.pose.rotation * w.localPlaneNormal).normalized();
    } else {
      const Mat3 r = w.pose.rotation.toRotationMatrix();
      for (size_t v = 0; v < w.localVertices.size(); ++v) {
        w.vertices[v] = r * w.localVertices[v] + w.pose.position;
      }
      // Normals turn with the wall; a pose that only translates keeps them. Only the wall
      // candidates' triangles are read by the wall stage: theirs turn now, the others' when
      // the candidates are next built (turnAllFaceNormals; the same r, so the same bits).
      if (w.faceNormalsRotation.coeffs() != w.pose.rotation.coeffs()) {
        if (w.activeTrianglesValid) {
          for (const int t : w.activeTriangles) w.faceNormals[t] = r * w.localFaceNormals[t];
          w.faceNormalsPartial = true;
        } else {
          for (size_t t = 0; t < w.triangles.size(); ++t) w.faceNormals[t] = r * w.localFaceNormals[t];
        }
        w.faceNormalsRotation = w.pose.rotation;
      }
    }
    w.poseChanged = false;
    w.movedSinceBuild = true;
  }
}

namespace {

/// The wall contacts of the candidate spheres wallCandSpheres[begin, end) (whole particles:
/// the chunk adds to its particles' loads alone) into `out`: contacts in sphere order, the
/// walls' wrench and work partial sums, energy terms and extremes.
AGRIDEM_HOT_CLONES void wallContactsOfChunk(WorldState& s, int begin, int end, WallChunk& out) {
  const int materialCount = s.materialCount;
  const double dt = s.dt;
  const bool allowAttractive = s.def.allowAttractiveNormalForce;
  out.contacts.clear();
  out.wrench.assign(s.walls.size(), WallWrench{});
  out.work.assign(s.walls.size(), 0.0);
  out.normalElastic = out.tangentialElastic = out.normalDamping = out.tangentialDamping = 0.0;
  out.friction = out.rolling = out.wallWork = out.elasticWork = 0.0;
  out.maxStiffness = out.maxOverlapRatio = 0.0;
  std::vector<FeatureHit>& hits = out.hits;
  std::vector<uint8_t>& prevUsed = s.scratchPrevUsed;  // entries of this chunk's spheres only
  double normalElastic = 0.0, tangentialElastic = 0.0, wallWork = 0.0;
  ContactDissipation dissipation;  // the trapezoid books (dem/contact_ledger.h)
  double maxStiffness = 0.0, maxOverlapRatio = 0.0;
  HertzMindlinResult r;
  if (begin >= end) return;
  // Last step's contacts from the chunk's first sphere on (ordered by sphere).
  size_t prevCursor = static_cast<size_t>(
      std::lower_bound(s.wallContactsPrev.begin(), s.wallContactsPrev.end(), s.wallCandSpheres[begin],
                       [](const WallContact& c, int sphere) { return c.sphere < sphere; }) -
      s.wallContactsPrev.begin());

  for (int m = begin; m < end; ++m) {
    const int i = s.wallCandSpheres[m];
    const int kBegin = s.wallCandStart[i], kEnd = s.wallCandStart[i + 1];
    const Vec3 p = s.spherePos[i];
    const double radius = s.radius[i];
    const double radius2 = radius * radius;

    // Touching features of this sphere.
    hits.clear();
    for (int k = kBegin; k < kEnd; ++k) {
      const int wi = s.wallCandWall[k], triangle = s.wallCandTri[k];
      const WallState& wall = s.walls[wi];
      if (triangle >= 0) {
        // A triangle is no closer than its plane: most candidates of the list (within the
        // skin) end here, before the closest-point search.
        const double h = (p - wall.vertices[wall.triangles[triangle][0]]).dot(wall.faceNormals[triangle]);
        if (h * h >= radius2) continue;
      }
      addTouchingFeature(wall, wi, triangle, p, radius2, hits);
    }
    if (hits.empty()) continue;
    if (hits.size() > 1) dropDuplicateFeatures(s, hits, p, radius);

    // Last step's contacts of this sphere (the history source), ordered by sphere.
    while (prevCursor < s.wallContactsPrev.size() && s.wallContactsPrev[prevCursor].sphere < i) ++prevCursor;
    size_t prevEnd = prevCursor;
    while (prevEnd < s.wallContactsPrev.size() && s.wallContactsPrev[prevEnd].sphere == i) ++prevEnd;

    const int o = s.owner[i];
    for (const FeatureHit& hit : hits) {
      if (!hit.kept) continue;
      const WallState& wall = s.walls[hit.wall];
      const double dist = std::sqrt(hit.distance2);
      Vec3 n;
      if (dist > 1e-12 * radius) {
        n = (p - hit.closest) / dist;  // from the wall to the sphere centre
      } else if (hit.triangle >= 0) {
        // Centre on the surface: take the face normal, on the side the sphere came from.
        const auto& t = wall.triangles[hit.triangle];
        n = (wall.vertices[t[1]] - wall.vertices[t[0]]).cross(wall.vertices[t[2]] - wall.vertices[t[0]]).normalized();
      } else {
        n = wall.planeNormal;
      }
      // Built in its place in the chunk's list (a contact is 216 bytes: no copy of it).
      WallContact& contact = out.contacts.emplace_back();
      contact.sphere = i;
      contact.wall = hit.wall;
      contact.overlap = radius - dist;
      // Inherit the spring of the closest-normal contact of last step (same sphere, wall).
      double bestDot = 0.5;
      size_t best = prevEnd;
      for (size_t q = prevCursor; q < prevEnd; ++q) {
        const WallContact& old = s.wallContactsPrev[q];
        if (old.wall != hit.wall || prevUsed[q]) continue;
        const double c = old.normal.dot(n);
        if (c > bestDot) { bestDot = c; best = q; }
      }
      if (best < prevEnd) {
        contact.shear = s.wallContactsPrev[best].shear;
        contact.history = s.wallContactsPrev[best].history;
        prevUsed[best] = 1;
        if (dist <= 1e-12 * radius) n = s.wallContactsPrev[best].normal;
      }
      contact.normal = n;

      // Relative velocity of the sphere against the wall at the middle of the overlap.
      const Vec3 point = p - (radius - 0.5 * contact.overlap) * n;
      const Vec3 arm = point - s.position[o];
      const Vec3 wallPointVelocity = wall.linearVelocity + wall.angularVelocity.cross(point - wall.pose.position);
      const Vec3 relVel = s.velocity[o] + s.angularVelocity[o].cross(arm) - wallPointVelocity;
      const double normalSpeed = relVel.dot(n);
      const Vec3 tangentialVelocity = relVel - normalSpeed * n;

      // Wall: infinite radius, so R* = r; m* = m of the particle against a wall of infinite
      // mass, the reduced mass with the wall's effective mass at the point along n when it has a
      // mass model (dem/wall_mass.h; a clump counts with its whole mass, as in the pair stage).
      const MaterialPairParams& par = s.pairParams[s.sphereMaterial[i] * materialCount + wall.material];
      DampingMass damping{s.mass[o], s.invMass[o]};
      if (wall.hasMassModel) {
        damping = reducedDampingMass(s.mass[o], s.invMass[o], wallInverseMassAt(wall.massModel, point, n));
      }
      hertzMindlin(par, radius, damping.mass, contact.overlap, normalSpeed, tangentialVelocity, n, contact.shear,
                   dt, allowAttractive, r);
      const Vec3 forceOnSphere = r.normalForce * n + r.tangentialForce;
      s.force[o] += forceOnSphere;
      s.torque[o] += arm.cross(forceOnSphere);

      // Reaction on the wall, its torque about the wall frame origin, and the power.
      WallWrench& wrench = out.wrench[hit.wall];
      wrench.force -= forceOnSphere;
      wrench.torque -= (point - wall.pose.position).cross(forceOnSphere);
      const double powerOnWall = -forceOnSphere.dot(wallPointVelocity);
      wrench.power += powerOnWall;
      ++wrench.contactCount;
      // The books: the trapezoid of each force over the step (dem/contact_ledger.h); the wall's
      // work is that of the mean force on the sphere over the wall point's displacement dt v_w,
      // the displacement the relative one dt v_rel is taken against.
      const ContactLoadHistory& last = contact.history;
      const Vec3 lastForce = last.normalElastic + last.normalDamping + last.tangentialSpring + last.tangentialDamping;
      const double stepWork = 0.5 * (lastForce + forceOnSphere).dot(wallPointVelocity) * dt;
      out.work[hit.wall] += stepWork;
      wallWork += stepWork;
      bookContactStep(r, n, dt * relVel, contact.history, dissipation);

      // Rolling friction acts on the particle; on the wall only if asked (EDEM leaves it out).
      if (par.rollingFriction > 0.0) {
        const Vec3& w = s.angularVelocity[o];
        const Vec3 relW = s.def.applyRollingTorqueToWalls ? Vec3(w - wall.angularVelocity) : w;
        const Vec3 tau = rollingFrictionTorque(par.rollingFriction, r.elasticNormalForce, arm.norm(), relW,
                                               maxRollingTorque(s, o, relW.norm()));
        s.torque[o] += tau;
        if (s.def.applyRollingTorqueToWalls) {
          wrench.torque -= tau;
          wrench.power -= tau.dot(wall.angularVelocity);
          const double rollingWork = 0.5 * (contact.history.rollingOnJ + tau).dot(wall.angularVelocity) * dt;
          out.work[hit.wall] += rollingWork;
          wallWork += rollingWork;
        }
        bookRollingStep(tau, relW, dt, contact.history.rollingOnJ, dissipation);
      }

      normalElastic += r.normalElasticEnergy;
      tangentialElastic += r.tangentialElasticEnergy;
      maxStiffness = std::max(maxStiffness, r.normalStiffness * damping.inverseMass);
      if (contact.overlap > kMaxOverlapRatio * radius) maxOverlapRatio = std::max(maxOverlapRatio, contact.overlap / radius);
    }
  }
  out.normalElastic = normalElastic;
  out.tangentialElastic = tangentialElastic;
  out.normalDamping = dissipation.normalDamping;
  out.tangentialDamping = dissipation.tangentialDamping;
  out.friction = dissipation.friction;
  out.rolling = dissipation.rolling;
  out.elasticWork = dissipation.elasticWork;
  out.wallWork = wallWork;
  out.maxStiffness = maxStiffness;
  out.maxOverlapRatio = maxOverlapRatio;
}

}  // namespace

void computeWallForces(WorldState& s) {
  for (WallState& w : s.walls) w.wrench = WallWrench{};
  s.wallContactsPrev.swap(s.wallContacts);
  s.wallContacts.clear();
  s.scratchPrevUsed.assign(s.wallContactsPrev.size(), 0);
  // Chunks of about kWallChunkSpheres candidate spheres, each boundary moved on to the next
  // particle's first sphere (a clump's spheres in one chunk): fixed for the step whatever the
  // thread count.
  const int candidateCount = static_cast<int>(s.wallCandSpheres.size());
  std::vector<int>& bounds = s.wallChunkBounds;
  bounds.clear();
  bounds.push_back(0);
  for (int m = kWallChunkSpheres; m < candidateCount; m += kWallChunkSpheres) {
    int b = std::max(m, bounds.back());
    while (b < candidateCount && s.owner[s.wallCandSpheres[b]] == s.owner[s.wallCandSpheres[b - 1]]) ++b;
    if (b < candidateCount && b > bounds.back()) bounds.push_back(b);
  }
  bounds.push_back(candidateCount);
  const int chunkCount = static_cast<int>(bounds.size()) - 1;
  if (static_cast<int>(s.wallChunks.size()) < chunkCount) s.wallChunks.resize(static_cast<size_t>(chunkCount));
  forEachChunk(chunkCount, stageThreads(s, candidateCount * kWallItemsPerCandidate),
               [&](int c) { wallContactsOfChunk(s, bounds[c], bounds[c + 1], s.wallChunks[c]); });
  // The chunks' sums in chunk order.
  double maxStiffness = s.maxStiffnessPerMass, maxOverlapRatio = s.maxOverlapRatio;
  for (int c = 0; c < chunkCount; ++c) {
    WallChunk& out = s.wallChunks[c];
    // The first chunk's list becomes the step's (swapped, not copied; the chunk reuses the
    // other buffer), the others' are appended.
    if (c == 0) s.wallContacts.swap(out.contacts);
    else s.wallContacts.insert(s.wallContacts.end(), out.contacts.begin(), out.contacts.end());
    for (size_t w = 0; w < s.walls.size(); ++w) {
      WallWrench& total = s.walls[w].wrench;
      total.force += out.wrench[w].force;
      total.torque += out.wrench[w].torque;
      total.power += out.wrench[w].power;
      total.contactCount += out.wrench[w].contactCount;
      s.walls[w].work += out.work[w];
    }
    s.energy.contactNormalElastic += out.normalElastic;
    s.energy.contactTangentialElastic += out.tangentialElastic;
    s.energy.dissipatedNormalDamping += out.normalDamping;
    s.energy.dissipatedTangentialDamping += out.tangentialDamping;
    s.energy.dissipatedFriction += out.friction;
    s.energy.dissipatedRollingFriction += out.rolling;
    s.energy.contactElasticWork += out.elasticWork;
    s.energy.workByWalls += out.wallWork;
    maxStiffness = std::max(maxStiffness, out.maxStiffness);
    maxOverlapRatio = std::max(maxOverlapRatio, out.maxOverlapRatio);
  }
  // Last step's contacts that no contact of this step took over: their last forces' half step
  // (dem/contact_ledger.h, bookContactEnd), in list order (the same for any thread count).
  ContactDissipation ended;
  for (size_t q = 0; q < s.wallContactsPrev.size(); ++q) {
    const WallContact& c = s.wallContactsPrev[q];
    if (s.scratchPrevUsed[q] || !c.history.set) continue;
    const WallState& wall = s.walls[c.wall];
    const int o = s.owner[c.sphere];
    const Vec3 point = s.spherePos[c.sphere] - s.radius[c.sphere] * c.normal;
    const Vec3 wallPointVelocity = wall.linearVelocity + wall.angularVelocity.cross(point - wall.pose.position);
    const Vec3 relVel = s.velocity[o] + s.angularVelocity[o].cross(point - s.position[o]) - wallPointVelocity;
    const Vec3& w = s.angularVelocity[o];
    const Vec3 relW = s.def.applyRollingTorqueToWalls ? Vec3(w - wall.angularVelocity) : w;
    bookContactEnd(c.history, s.dt * relVel, Vec3::Zero(), s.dt * relW, ended);
    const ContactLoadHistory& h = c.history;
    double work = 0.5 * (h.normalElastic + h.normalDamping + h.tangentialSpring + h.tangentialDamping)
                            .dot(wallPointVelocity) * s.dt;
    if (s.def.applyRollingTorqueToWalls) work += 0.5 * h.rollingOnJ.dot(wall.angularVelocity) * s.dt;
    s.walls[c.wall].work += work;
    s.energy.workByWalls += work;
  }
  s.energy.dissipatedNormalDamping += ended.normalDamping;
  s.energy.dissipatedTangentialDamping += ended.tangentialDamping;
  s.energy.dissipatedRollingFriction += ended.rolling;
  s.energy.contactElasticWork += ended.elasticWork;
  s.wallContactCount = static_cast<int>(s.wallContacts.size());
  s.maxStiffnessPerMass = maxStiffness;
  s.maxOverlapRatio = maxOverlapRatio;
}

}  // namespace dem
