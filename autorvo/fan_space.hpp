// AutoRVO fan spaces (paper 4.1.1, spec 3.6 step 2): the angular gaps between the occlusions that
// neighbours and obstacles cast on the agent's steering range, their widths, and the preferred
// direction d° chosen from them. Pure functions over caller-owned buffers (no allocation once the
// vectors are warm).
//
// Angles here are *relative* to the agent's heading (rad, counter-clockwise positive, so negative
// angles are to the right) and live in [-span, span]; points are in world coordinates.
#pragma once
#include <vector>

#include "engine/core/geometry.hpp"

namespace arvo {

/// Where the fan is cast from and how far it reaches.
struct FanFrame {
  Vec2 apex;             ///< reference point (m): p_f for vehicles, the centre for pedestrians
  double heading = 0.0;  ///< world heading of the agent (rad); relative angle 0
  double span = 0.6;     ///< half-angle of the fan (rad), in (0, pi/2]: phi_max or pi/2
  double range = 10.0;   ///< fan radius D_n (m), > 0: fan vertices and polygon clipping
  /// Occluders whose nearest point is farther than this (m) are ignored: they lie beyond the goal
  /// and cannot block the way to it. +infinity disables the cut.
  double cut = 1e300;
};

/// An occluded angular interval, clipped to [-span, span] (a merged list after buildFanGaps).
struct Occlusion {
  double lo = 0.0;   ///< relative angle of the right end (rad)
  double hi = 0.0;   ///< relative angle of the left end (rad), >= lo
  Vec2 lo_point;     ///< world point on the occluder's boundary at the right end (tangent point)
  Vec2 hi_point;     ///< same at the left end
  int source = -1;   ///< caller's tag of the occluder (first contributor after merging)
};

/// One fan space: a gap between occlusions or steering limits.
struct FanGap {
  double lo = 0.0;         ///< relative angle of the right side (rad)
  double hi = 0.0;         ///< relative angle of the left side (rad), > lo
  Vec2 lo_point;           ///< boundary point of the right side (tangent point or fan vertex)
  Vec2 hi_point;           ///< boundary point of the left side
  bool lo_limit = false;   ///< the right side is the steering limit -span (lo_point = fan vertex)
  bool hi_limit = false;   ///< the left side is the steering limit +span
  double width = 0.0;      ///< w1 + w2 (m): boundary points' distances from the bisector line
  bool free = false;       ///< width > sigma * agent width
};

/// World point of the fan vertex at relative angle `rel`: apex + range * direction.
Vec2 fanVertex(const FanFrame& f, double rel);

/// Occlusion of one disc (appended when it intersects the fan). An apex inside the disc blocks
/// the whole fan.
void addCircleOcclusion(const FanFrame& f, const Circle& c, int source,
                        std::vector<Occlusion>& out);
/// Occlusion of a tuple (hull of two discs): the angular hull of its two discs' intervals.
void addTupleOcclusion(const FanFrame& f, const Tuple& t, int source, std::vector<Occlusion>& out);
/// Occlusion of a segment clipped to the disc of radius min(range, cut) about the apex.
void addSegmentOcclusion(const FanFrame& f, Vec2 a, Vec2 b, int source,
                         std::vector<Occlusion>& out);
/// Every tuple of a placed shape.
void addShapeOcclusions(const FanFrame& f, const PlacedShape& s, int source,
                        std::vector<Occlusion>& out);
/// Every edge of a polygon (an apex inside the polygon blocks the whole fan).
void addPolygonOcclusions(const FanFrame& f, const Polygon& poly, int source,
                          std::vector<Occlusion>& out);

/// Sorts and merges `occ` in place (it becomes the merged, ascending list) and writes the gaps
/// between merged occlusions and the steering limits to `gaps` (ascending, right to left).
/// A gap is free when its width exceeds free_width (= sigma * agent width, m).
void buildFanGaps(const FanFrame& f, std::vector<Occlusion>& occ, double free_width,
                  std::vector<FanGap>& gaps);

/// Index of the gap containing the relative angle (ends included), -1 if occluded.
int gapContaining(const std::vector<FanGap>& gaps, double rel);

/// True when the agent fits along the relative direction `rel` inside gap g: every side that is
/// an occluder's boundary point t (not a steering limit) lies at least agent_width/2 from the ray
/// apex + s dir(rel).
bool fitsInGap(const FanFrame& f, const FanGap& g, double rel, double agent_width);

/// True when the goal direction (relative angle, clamped into the fan) lies in a free gap with
/// room for the agent (fitsInGap).
bool goalDirectionFree(const FanFrame& f, const std::vector<FanGap>& gaps, double goal_rel,
                       double agent_width);

/// The preferred direction d° (spec 3.6 step 2).
struct PreferredDirection {
  double rel = 0.0;        ///< relative angle of d° (rad); equals goal_rel when not detouring
  bool goal_free = false;  ///< the (clamped) goal direction lies in a free gap
  bool detour = false;     ///< d° was rotated into another free gap
  int gap = -1;            ///< gap d° lies in (-1: goal direction taken with no free gap)
};

/// d° = goal direction if it lies in a free gap with room for the agent (goalDirectionFree), or
/// if no free gap exists. Otherwise the free gap angularly nearest to the goal direction (the
/// goal's own gap, at distance 0, when it is free but too tight at the goal direction), entered
/// from its side nearer the goal so that the side's boundary point t lies at distance
/// agent_width/2 from the ray apex + s d°:
///   rel = side angle -/+ asin((agent_width/2) / |t - apex|), never past the gap's bisector.
/// Gaps left of the goal direction count as right_bias (rad, >= 0) farther, and exact ties go to
/// the right-hand gap, so agents meeting head-on both keep right even with rounding noise.
/// goal_rel may lie outside the fan; it is clamped to [-span, span] for the tests.
PreferredDirection choosePreferredDirection(const FanFrame& f, const std::vector<FanGap>& gaps,
                                            double goal_rel, double agent_width,
                                            double right_bias = 0.0);

}  // namespace arvo
