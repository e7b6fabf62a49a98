// CTMAT geometry: circles joined by tangent segments ("tuples" = convex hull of two discs).
// Exact closed forms from the spec (autorvo-spec.md section 2). All lengths in metres.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "engine/core/vec2.hpp"

namespace arvo {

struct Circle {
  Vec2 c;          ///< centre (m)
  double r = 0.0;  ///< radius (m), >= 0
};

/// Convex hull of two discs (a tapered capsule). An isolated circle is a tuple with a == b.
struct Tuple {
  Circle a;
  Circle b;
};

/// A CTMAT shape in its body frame: circles plus edges (pairs of circle indices) that form tuples.
/// Circles that appear in no edge are isolated circles.
struct CtmatShape {
  std::vector<Circle> circles;
  std::vector<std::pair<int, int>> edges;

  /// The shape as a list of tuples (edges first, then isolated circles as degenerate tuples).
  std::vector<Tuple> tuples() const;
  /// Smallest enclosing circle of the body-frame shape is not needed; this is a cheap bound:
  /// centre = midpoint of the circle-centre bounding box, radius = max |c_i - centre| + r_i.
  Circle boundingCircle() const;
};

/// A shape placed in the world: tuples in world coordinates plus a bounding circle.
struct PlacedShape {
  std::vector<Tuple> tuples;
  Circle bound;
  /// The pose's heading and its (cos, sin) as the placement took them, so that others who need
  /// that unit vector at this heading (ORCA's velocity vectors) need no sincos of their own.
  double theta = 0.0;
  Vec2 heading{1.0, 0.0};
};

/// Places a body-frame shape at a pose.
PlacedShape placeShape(const CtmatShape& shape, const Pose& pose);
/// Same, reusing the output's storage (no allocation once warm). `heading`, when given, must be
/// unitFromAngle(pose.theta) (a caller that has it saves the sincos); `body_bound`, when given,
/// must be shape.boundingCircle() (a caller placing many agents of one shape saves its hypots).
void placeShapeInto(const CtmatShape& shape, const Pose& pose, PlacedShape& out,
                    const Vec2* heading = nullptr, const Circle* body_bound = nullptr);

/// Signed distance from point x to tuple T (negative inside). Exact inside and outside.
double signedDistanceToTuple(const Tuple& t, Vec2 x);

/// Separation between two tuples: > 0 is the exact gap, <= 0 means they overlap (the value is then
/// not the depth; use tuplePenetrationDepth).
double tupleSeparation(const Tuple& p, const Tuple& q);

/// Signed distance between two tuples: exact gap when apart, minus the penetration depth
/// (minimum translation distance) when overlapping. Uses the hull-of-4-discs Minkowski form.
double tupleSignedDistance(const Tuple& p, const Tuple& q);

/// Penetration depth of two overlapping tuples (0 when apart).
double tuplePenetrationDepth(const Tuple& p, const Tuple& q);

/// Agent-agent separation: min over tuple pairs with a bounding-circle broad phase.
/// > 0 exact gap, <= 0 overlap.
double shapeSeparation(const PlacedShape& a, const PlacedShape& b);

/// Penetration depth of two placed shapes: the largest depth over overlapping tuple pairs
/// (0 when apart). For convex shapes this equals the depth of the whole shapes' overlap only
/// per piece; documented in docs/geometry.md.
double shapePenetrationDepth(const PlacedShape& a, const PlacedShape& b);

/// Signed distance of the point x to a convex hull of discs sum_k B(o_k, rho_k), exact
/// (spec 2.5 "general convex S"), negative inside.
double hullOfDiscsSignedDistance(const Circle* discs, std::size_t n, Vec2 x);

/// The Minkowski sum B (+) (-A) of two placed shapes: one hull of 4 discs per tuple pair.
/// The origin lies inside iff the shapes overlap; its distance to the set is their separation.
struct MinkowskiSum {
  std::vector<std::array<Circle, 4>> pieces;
};
MinkowskiSum minkowskiSum(const PlacedShape& a, const PlacedShape& b);
/// Signed distance of the origin to the Minkowski sum (negative when the origin is inside).
double originSignedDistance(const MinkowskiSum& s);

/// Ray-entry time: smallest s >= 0 such that s*w lies in the Minkowski sum (agents start to
/// overlap when A moves with velocity w relative to B). Returns 0 if already overlapping and
/// +infinity if never. Units: seconds when w is in m/s.
double rayEntryTime(const MinkowskiSum& s, Vec2 w);

/// Segment-segment intersection test (closed segments).
bool segmentsIntersect(Vec2 a1, Vec2 a2, Vec2 b1, Vec2 b2);
/// Distance from point x to segment [a, b].
double pointSegmentDistance(Vec2 x, Vec2 a, Vec2 b);

/// A static polygon obstacle (world frame, any simple polygon, either winding).
struct Polygon {
  std::vector<Vec2> vertices;
};
bool pointInPolygon(const Polygon& poly, Vec2 x);
/// Signed distance of the point to the polygon boundary (negative inside).
double polygonSignedDistance(const Polygon& poly, Vec2 x);
/// Separation between a placed shape and a polygon: > 0 exact gap; < 0 overlap with value
/// = -(penetration depth estimate: largest depth of a tuple's end circle or edge intersection).
double shapePolygonSignedDistance(const PlacedShape& a, const Polygon& poly);

// ---------------------------------------------------------------------------------------------
// Prepared tuples: the spec 2.5 closed forms with the per-tuple constants (axis, length, taper)
// computed once per shape and only rotated when the shape is placed, and sqrt instead of hypot.
// The hot paths (AutoRVO's rollout, CND) call these thousands of times per decision, so the
// per-query kernels are inline. Values agree with the exact kernels above to rounding (~1e-15 m).

/// A tuple with its constants. For a disc (one circle holds the other) b == a and disc = true.
struct PreparedTuple {
  Vec2 a, b;                      ///< end-circle centres (m)
  double ra = 0.0, rb = 0.0;      ///< end-circle radii (m)
  Vec2 u{1.0, 0.0};               ///< unit axis a -> b
  double len = 0.0;               ///< |b - a| (m)
  double sinb = 0.0, cosb = 1.0;  ///< taper angle: sin = (ra - rb) / len
  bool disc = false;
  Vec2 mid;                       ///< centre of the tuple's bounding disc
  double bound_r = 0.0;           ///< its radius (m)
};

/// A shape as prepared tuples plus a bounding disc of the whole shape.
struct PreparedShape {
  std::vector<PreparedTuple> t;
  Circle bound;  ///< same as PlacedShape::bound
};

PreparedTuple prepareTuple(const Circle& c1, const Circle& c2);
/// A body-frame shape, ready to be placed (tuples in CtmatShape::tuples() order).
PreparedShape prepareShape(const CtmatShape& shape);
/// Polygon edges as zero-radius tuples (a closed ring for >= 3 vertices, one segment for 2).
PreparedShape preparePolygonEdges(const Polygon& poly);
/// Rigid placement of a prepared body-frame shape (no allocation once `out` has the capacity).
void placePrepared(const PreparedShape& body, const Pose& pose, PreparedShape& out);

namespace detail {
/// |v| via sqrt: std::hypot guards against overflow and is several times slower.
inline double sqrtNorm(Vec2 v) { return std::sqrt(v.x * v.x + v.y * v.y); }
}  // namespace detail

/// Signed distance from x to a prepared tuple (negative inside).
inline double preparedSignedDistance(const PreparedTuple& t, Vec2 x) {
  const Vec2 rel = x - t.a;
  if (t.disc) return std::sqrt(normSq(rel)) - t.ra;
  const double a = dot(rel, t.u);
  const double b = std::abs(cross(t.u, rel));
  const double k = a * t.cosb - b * t.sinb;
  if (k < 0.0) return std::sqrt(a * a + b * b) - t.ra;
  if (k > t.len * t.cosb) {
    const double d = a - t.len;
    return std::sqrt(d * d + b * b) - t.rb;
  }
  return a * t.sinb + b * t.cosb - t.ra;
}

/// Tuple-tuple separation with tupleSeparation's contract: exact gap when apart, <= 0 overlap.
inline double preparedTupleSeparation(const PreparedTuple& p, const PreparedTuple& q) {
  const double d = std::min(std::min(preparedSignedDistance(p, q.a) - q.ra,
                                     preparedSignedDistance(p, q.b) - q.rb),
                            std::min(preparedSignedDistance(q, p.a) - p.ra,
                                     preparedSignedDistance(q, p.b) - p.rb));
  if (!segmentsIntersect(p.a, p.b, q.a, q.b)) return d;
  const Vec2 dp = p.b - p.a, dq = q.b - q.a;
  const double den = cross(dp, dq);
  if (den == 0.0) return std::min(d, 0.0);
  const Vec2 r = q.a - p.a;
  const double sp = std::clamp(cross(r, dq) / den, 0.0, 1.0);
  const double tq = std::clamp(cross(r, dp) / den, 0.0, 1.0);
  return std::min(d, -(p.ra + sp * (p.rb - p.ra)) - (q.ra + tq * (q.rb - q.ra)));
}

/// Shape separation where only values up to `need` (m) matter: exact (as shapeSeparation)
/// whenever the separation is <= need, otherwise some value > need (a bounding-disc lower
/// bound). Tuple pairs whose bounds are farther apart than `need` are never evaluated exactly.
inline double preparedShapeSeparation(const PreparedShape& a, const PreparedShape& b,
                                      double need) {
  double best = std::numeric_limits<double>::infinity();
  for (const PreparedTuple& p : a.t) {
    const double lower_p = detail::sqrtNorm(p.mid - b.bound.c) - p.bound_r - b.bound.r;
    if (lower_p > need) {
      best = std::min(best, lower_p);
      continue;
    }
    for (const PreparedTuple& q : b.t) {
      const double lower = detail::sqrtNorm(p.mid - q.mid) - p.bound_r - q.bound_r;
      if (lower > need) {
        best = std::min(best, lower);
        continue;
      }
      if (lower >= best) continue;
      best = std::min(best, preparedTupleSeparation(p, q));
    }
  }
  return best;
}

/// Shape-polygon separation with the same contract (`edges` = preparePolygonEdges(poly)); a
/// connected shape wholly inside the polygon is reported as overlapping (negative; the inside
/// test looks at the first tuple only).
inline double preparedPolygonSeparation(const PreparedShape& a, const PreparedShape& edges,
                                        const Polygon& poly, double need) {
  const double sep = preparedShapeSeparation(a, edges, need);
  if (sep > 0.0 && !a.t.empty() && poly.vertices.size() >= 3 && pointInPolygon(poly, a.t[0].a))
    return -sep;
  return sep;
}

}  // namespace arvo
