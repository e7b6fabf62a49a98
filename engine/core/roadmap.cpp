#include "engine/core/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <utility>

namespace arvo {
namespace {

double segmentSegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return 0.0;
  return std::min({pointSegmentDistance(a, c, d), pointSegmentDistance(b, c, d),
                   pointSegmentDistance(c, a, b), pointSegmentDistance(d, a, b)});
}

double pointSegmentDistanceSq(Vec2 x, Vec2 a, Vec2 b) {  // pointSegmentDistance squared
  const Vec2 ab = b - a;
  const double len_sq = normSq(ab);
  const double t = len_sq > 0.0 ? std::clamp(dot(x - a, ab) / len_sq, 0.0, 1.0) : 0.0;
  return normSq(x - (a + ab * t));
}

/// segmentSegmentDistance(a, b, c, d) < limit with the same decision, from squared distances
/// where they clear the limit by a relative 1e-9 (hypot is the dear part), else exactly.
bool segmentsCloser(Vec2 a, Vec2 b, Vec2 c, Vec2 d, double limit) {
  if (!(limit > 0.0)) return false;  // distances are >= 0
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  const double sq = std::min({pointSegmentDistanceSq(a, c, d), pointSegmentDistanceSq(b, c, d),
                              pointSegmentDistanceSq(c, a, b), pointSegmentDistanceSq(d, a, b)});
  const double hi = limit * (1.0 + 1e-9), lo = limit * (1.0 - 1e-9);
  if (sq > hi * hi) return false;
  if (sq < lo * lo) return true;
  return segmentSegmentDistance(a, b, c, d) < limit;
}

double signedArea(const Polygon& p) {
  double s = 0.0;
  const std::size_t n = p.vertices.size();
  for (std::size_t i = 0; i < n; ++i) s += cross(p.vertices[i], p.vertices[(i + 1) % n]);
  return 0.5 * s;
}

/// Slack below the clearance a sight line may have (m): roadmap edges run exactly at it.
constexpr double kSlack = 1e-6;

}  // namespace

Vec2 pointAlong(const std::vector<Vec2>& path, double distance) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double leg = norm(path[k] - path[k - 1]);
    if (leg >= distance && leg > 0.0) return path[k - 1] + (path[k] - path[k - 1]) * (distance / leg);
    distance -= leg;
  }
  return path.empty() ? Vec2{} : path.back();
}

Roadmap::Roadmap(const std::vector<Polygon>& obstacles, double clearance)
    : obstacles_(obstacles), clearance_(clearance) {
  for (const Polygon& poly : obstacles_) {
    Box b{{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()},
          {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}};
    for (const Vec2 v : poly.vertices) {
      b.lo = {std::min(b.lo.x, v.x), std::min(b.lo.y, v.y)};
      b.hi = {std::max(b.hi.x, v.x), std::max(b.hi.y, v.y)};
    }
    boxes_.push_back(b);
  }
  for (const Polygon& poly : obstacles_) {
    const std::size_t n = poly.vertices.size();
    if (n < 3) continue;
    const double orient = signedArea(poly) >= 0.0 ? 1.0 : -1.0;  // +1: counter-clockwise
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 prev = poly.vertices[(i + n - 1) % n], v = poly.vertices[i],
                 next = poly.vertices[(i + 1) % n];
      const Vec2 e1 = v - prev, e2 = next - v;
      if (orient * cross(e1, e2) <= 0.0) continue;  // reflex (or flat) corner: no way round it
      const double l1 = norm(e1), l2 = norm(e2);
      if (l1 < 1e-12 || l2 < 1e-12) continue;
      // Outward normals: right of each edge for a counter-clockwise polygon.
      const Vec2 n1 = orient * Vec2{e1.y / l1, -e1.x / l1};
      const Vec2 n2 = orient * Vec2{e2.y / l2, -e2.x / l2};
      Vec2 miter = (n1 + n2) * (clearance / (1.0 + dot(n1, n2)));
      const double m = norm(miter);
      if (m > 3.0 * clearance) miter = miter * (3.0 * clearance / m);
      const Vec2 node = v + miter;
      // A corner inside another obstacle's clearance is no way through.
      if (pointClearance(node) < clearance - 1e-6) continue;
      nodes_.push_back(node);
    }
  }
  for (const Vec2 node : nodes_) node_outside_.push_back(outsideAll(node));
  const std::size_t m = nodes_.size();
  edge_.assign(m * m, -1.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      if (visible(nodes_[i], nodes_[j], clearance_, node_outside_[i], node_outside_[j])) edge_[i * m + j] = edge_[j * m + i] = norm(nodes_[j] - nodes_[i]);
}

bool Roadmap::outsideAll(Vec2 x) const {
  for (const Polygon& poly : obstacles_)
    if (pointInPolygon(poly, x)) return false;
  return true;
}

double Roadmap::pointClearance(Vec2 x) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon& poly : obstacles_) best = std::min(best, polygonSignedDistance(poly, x));
  return std::max(0.0, best);
}

bool Roadmap::visible(Vec2 a, Vec2 b, double need, bool a_outside, bool b_outside) const {
  const double limit = need - kSlack;
  const Vec2 lo{std::min(a.x, b.x) - need, std::min(a.y, b.y) - need};
  const Vec2 hi{std::max(a.x, b.x) + need, std::max(a.y, b.y) + need};
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const Box& box = boxes_[k];
    if (box.hi.x < lo.x || box.lo.x > hi.x || box.hi.y < lo.y || box.lo.y > hi.y) continue;
    const Polygon& poly = obstacles_[k];
    const std::size_t n = poly.vertices.size();
    if ((!a_outside && pointInPolygon(poly, a)) || (!b_outside && pointInPolygon(poly, b))) return false;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 c = poly.vertices[i], d = poly.vertices[(i + 1) % n];
      // An edge whose box lies farther than the limit from the sight line's box cannot be
      // nearer than it (the margin keeps the exact test's decision where they are close).
      const double gap_x = std::max(std::min(c.x, d.x) - std::max(a.x, b.x),
                                    std::min(a.x, b.x) - std::max(c.x, d.x));
      const double gap_y = std::max(std::min(c.y, d.y) - std::max(a.y, b.y),
                                    std::min(a.y, b.y) - std::max(c.y, d.y));
      if (std::max(gap_x, gap_y) > limit + 1e-9 * (1.0 + std::abs(limit))) continue;
      if (segmentsCloser(a, b, c, d, limit)) return false;
    }
  }
  return true;
}

bool Roadmap::search(Vec2 from, Vec2 goal, std::vector<double>& dist, std::vector<int>& first,
                     std::vector<int>& prev) const {
  // Near its ends a sight line only needs the room its end point has.
  const double need_from = std::min(clearance_, 0.9 * pointClearance(from));
  const double need_goal = std::min(clearance_, 0.9 * pointClearance(goal));
  const bool from_out = outsideAll(from), goal_out = outsideAll(goal);
  if (visible(from, goal, std::min(need_from, need_goal), from_out, goal_out)) return false;
  const std::size_t m = nodes_.size();
  // Per-thread buffers: decide() allocates nothing once warm.
  thread_local std::vector<double> to_goal;
  thread_local std::vector<char> done;
  dist.assign(m + 1, std::numeric_limits<double>::infinity());
  first.assign(m + 1, -1);
  prev.assign(m + 1, -1);
  to_goal.assign(m, -1.0);
  done.assign(m + 1, 0);
  for (std::size_t j = 0; j < m; ++j)
    if (visible(nodes_[j], goal, need_goal, node_outside_[j], goal_out)) to_goal[j] = norm(goal - nodes_[j]);
  using Item = std::pair<double, int>;
  thread_local std::vector<Item> open;  // min-heap on path length
  open.clear();
  auto push = [](Item it) {
    open.push_back(it);
    std::push_heap(open.begin(), open.end(), std::greater<Item>{});
  };
  for (std::size_t j = 0; j < m; ++j) {
    if (!visible(from, nodes_[j], need_from, from_out, node_outside_[j])) continue;
    dist[j] = norm(nodes_[j] - from);
    first[j] = static_cast<int>(j);
    push({dist[j], static_cast<int>(j)});
  }
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), std::greater<Item>{});
    const auto [d, u] = open.back();
    open.pop_back();
    if (done[static_cast<std::size_t>(u)]) continue;
    done[static_cast<std::size_t>(u)] = 1;
    if (u == static_cast<int>(m)) break;
    const std::size_t uu = static_cast<std::size_t>(u);
    auto relax = [&](std::size_t v, double w) {
      if (d + w < dist[v] - 1e-12) {
        dist[v] = d + w;
        first[v] = first[uu];
        prev[v] = u;
        push({dist[v], static_cast<int>(v)});
      }
    };
    for (std::size_t v = 0; v < m; ++v)
      if (edge_[uu * m + v] >= 0.0) relax(v, edge_[uu * m + v]);
    if (to_goal[uu] >= 0.0) relax(m, to_goal[uu]);
  }
  return true;
}

Waypoint Roadmap::next(Vec2 from, Vec2 goal) const {
  Waypoint direct{goal, 0.0, true};
  if (obstacles_.empty() || nodes_.empty()) return direct;
  thread_local std::vector<double> dist;
  thread_local std::vector<int> first, prev;  // first corner on the best path to each node
  if (!search(from, goal, dist, first, prev)) return direct;
  const std::size_t m = nodes_.size();
  if (first[m] < 0) return direct;
  const std::size_t k = static_cast<std::size_t>(first[m]);
  return {nodes_[k], dist[m] - dist[k], false};
}

std::vector<Vec2> Roadmap::route(Vec2 from, Vec2 goal) const {
  if (obstacles_.empty()) return {from, goal};
  std::vector<double> dist;
  std::vector<int> first, prev;
  if (!search(from, goal, dist, first, prev)) return {from, goal};
  const std::size_t m = nodes_.size();
  if (first[m] < 0) return {};
  std::vector<Vec2> path{goal};
  for (int u = prev[m]; u >= 0; u = prev[static_cast<std::size_t>(u)])
    path.push_back(nodes_[static_cast<std::size_t>(u)]);
  path.push_back(from);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace arvo
