// CTMAT geometry: circles joined by tangent segments ("tuples" = convex hull of two discs).
// Exact closed forms from the spec (autorvo-spec.md section 2). All lengths in metres.
#pragma once
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "engine/vec2.hpp"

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
};

/// Places a body-frame shape at a pose.
PlacedShape placeShape(const CtmatShape& shape, const Pose& pose);
/// Same, reusing the output's storage (no allocation once warm).
void placeShapeInto(const CtmatShape& shape, const Pose& pose, PlacedShape& out);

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

}  // namespace arvo
