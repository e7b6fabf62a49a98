// Box2D contact sanity check. Box2D works in float; every narrow-phase query is expressed relative
// to the first tuple's midpoint so that float rounding stays at micrometres even far from the
// world origin.
#include "engine/core/contact_check.hpp"

#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arvo {
namespace {

/// Points per circle in a tuple's vertex cloud. Inscribed points under-estimate the circle by
/// R(1 - cos(pi/48)) = 0.0021 R: 1.5 mm for the car's largest core circle (R = 0.7 m).
constexpr int kCirclePoints = 48;
/// Radii within this of the tuple's smaller radius collapse to the centre point (m).
constexpr double kRadiusEps = 1e-9;
/// Core distance below which Box2D's cores count as overlapping (m).
constexpr float kDeepCore = 1e-6f;
/// Triangles with a smaller area (m^2) or edge (m) are dropped: Box2D's b2PolygonShape::Set
/// welds points closer than 0.5 * b2_linearSlop and asserts on degenerate hulls.
constexpr double kMinTriangleArea = 1e-5;
constexpr double kMinTriangleEdge = 5.0 * b2_linearSlop;

struct UnitCircle {
  double c[kCirclePoints];
  double s[kCirclePoints];
  UnitCircle() {
    for (int k = 0; k < kCirclePoints; ++k) {
      const double a = kTwoPi * static_cast<double>(k) / kCirclePoints;
      c[k] = std::cos(a);
      s[k] = std::sin(a);
    }
  }
};
const UnitCircle& unitCircle() {
  static const UnitCircle u;
  return u;
}

b2Vec2 toB2(Vec2 v) { return b2Vec2(static_cast<float>(v.x), static_cast<float>(v.y)); }

bool finiteTuple(const Tuple& t) {
  return isFinite(t.a.c) && isFinite(t.b.c) && std::isfinite(t.a.r) && std::isfinite(t.b.r);
}

Vec2 tupleMid(const Tuple& t) { return (t.a.c + t.b.c) * 0.5; }

/// Appends the tuple's core cloud (relative to `mid`): points on circles of radius r_i - r_min,
/// or the centre when r_i == r_min. Returns r_min, the proxy radius.
double appendTupleCloud(const Tuple& t, Vec2 mid, std::vector<b2Vec2>& out) {
  const double rmin = std::max(0.0, std::min(t.a.r, t.b.r));
  const UnitCircle& u = unitCircle();
  auto addCircle = [&](const Circle& c) {
    const double core = c.r - rmin;
    const Vec2 rel = c.c - mid;
    if (core <= kRadiusEps) {
      out.push_back(toB2(rel));
      return;
    }
    for (int k = 0; k < kCirclePoints; ++k)
      out.push_back(toB2({rel.x + core * u.c[k], rel.y + core * u.s[k]}));
  };
  addCircle(t.a);
  // An isolated circle (a == b) is one disc: a second copy would only duplicate vertices.
  if (!(t.a.c == t.b.c && t.a.r == t.b.r)) addCircle(t.b);
  return rmin;
}

/// b2Distance between two proxies placed at offsets (no rotation): core distance (m).
float coreDistance(const b2DistanceProxy& a, const b2DistanceProxy& b, Vec2 offset_b) {
  b2DistanceInput in;
  in.proxyA = a;
  in.proxyB = b;
  in.transformA.SetIdentity();
  in.transformB.Set(toB2(offset_b), 0.0f);
  in.useRadii = false;
  b2SimplexCache cache;
  cache.count = 0;
  b2DistanceOutput out;
  b2Distance(&out, &cache, &in);
  return out.distance;
}

struct Aabb {
  double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;
  bool overlaps(const Aabb& o, double margin) const {
    return lo_x - margin <= o.hi_x && o.lo_x - margin <= hi_x && lo_y - margin <= o.hi_y &&
           o.lo_y - margin <= hi_y;
  }
  b2AABB toB2(double fatten) const {
    b2AABB box;
    box.lowerBound = b2Vec2(static_cast<float>(lo_x - fatten), static_cast<float>(lo_y - fatten));
    box.upperBound = b2Vec2(static_cast<float>(hi_x + fatten), static_cast<float>(hi_y + fatten));
    return box;
  }
};

Aabb tupleAabb(const Tuple& t) {
  Aabb b;
  b.lo_x = std::min(t.a.c.x - t.a.r, t.b.c.x - t.b.r);
  b.lo_y = std::min(t.a.c.y - t.a.r, t.b.c.y - t.b.r);
  b.hi_x = std::max(t.a.c.x + t.a.r, t.b.c.x + t.b.r);
  b.hi_y = std::max(t.a.c.y + t.a.r, t.b.c.y + t.b.r);
  return b;
}

/// A tuple-level pair awaiting the narrow phase: agents (or agent and obstacle) a, b, the
/// slots / triangle involved and a cheap lower bound of their signed separation.
struct Candidate {
  int a;
  int b;
  double lower_bound;
  int first;   ///< slot of agent a
  int second;  ///< slot of agent b, or triangle index
  bool operator<(const Candidate& o) const {
    if (a != o.a) return a < o.a;
    if (b != o.b) return b < o.b;
    if (lower_bound != o.lower_bound) return lower_bound < o.lower_bound;
    return second != o.second ? second < o.second : first < o.first;
  }
};

/// Whole agent inside the polygon: every tuple has its first centre inside and touches no edge.
bool shapeInsidePolygon(const PlacedShape& s, const Polygon& poly) {
  const std::size_t n = poly.vertices.size();
  if (n < 3 || s.tuples.empty()) return false;
  for (const Tuple& t : s.tuples) {
    if (!pointInPolygon(poly, t.a.c)) return false;
    for (std::size_t i = 0; i < n; ++i) {
      const Tuple edge{{poly.vertices[i], 0.0}, {poly.vertices[(i + 1) % n], 0.0}};
      if (tupleSeparation(edge, t) <= 0.0) return false;
    }
  }
  return true;
}

double signedArea(const Polygon& poly) {
  double a = 0.0;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) a += cross(poly.vertices[i], poly.vertices[(i + 1) % n]);
  return 0.5 * a;
}

}  // namespace

void ContactReport::clear() {
  agent_pairs.clear();
  obstacle_hits.clear();
  min_separation = std::numeric_limits<double>::infinity();
  min_separation_a = -1;
  min_separation_b = -1;
  min_obstacle_separation = std::numeric_limits<double>::infinity();
  candidate_pairs = 0;
}

std::vector<std::array<int, 3>> triangulatePolygon(const Polygon& poly) {
  std::vector<std::array<int, 3>> tris;
  const int n = static_cast<int>(poly.vertices.size());
  if (n < 3) return tris;
  const std::vector<Vec2>& v = poly.vertices;
  // Orientation-relative tolerance for "collinear".
  double extent = 0.0;
  for (const Vec2& p : v) extent = std::max({extent, std::fabs(p.x - v[0].x), std::fabs(p.y - v[0].y)});
  const double eps = 1e-12 * std::max(1.0, extent * extent);

  std::vector<int> ring(n);
  const bool ccw = signedArea(poly) >= 0.0;
  for (int i = 0; i < n; ++i) ring[i] = ccw ? i : n - 1 - i;

  auto isEar = [&](int m, int k) {
    const int ia = ring[(k + m - 1) % m], ib = ring[k], ic = ring[(k + 1) % m];
    const Vec2 a = v[ia], b = v[ib], c = v[ic];
    if (cross(b - a, c - b) <= eps) return false;  // reflex or flat corner
    for (int j = 0; j < m; ++j) {
      const int ip = ring[j];
      if (ip == ia || ip == ib || ip == ic) continue;
      const Vec2 p = v[ip];
      if (p == a || p == b || p == c) continue;  // duplicated vertex (bridge): not blocking
      if (cross(b - a, p - a) >= -eps && cross(c - b, p - b) >= -eps && cross(a - c, p - c) >= -eps)
        return false;
    }
    return true;
  };
  // Prefer well-shaped ears (2*area / longest edge^2) so few slivers reach Box2D.
  auto quality = [&](int m, int k) {
    const Vec2 a = v[ring[(k + m - 1) % m]], b = v[ring[k]], c = v[ring[(k + 1) % m]];
    const double longest = std::max({normSq(b - a), normSq(c - b), normSq(a - c)});
    return longest > 0.0 ? cross(b - a, c - b) / longest : 0.0;
  };

  while (static_cast<int>(ring.size()) > 3) {
    const int m = static_cast<int>(ring.size());
    int flat = -1;
    for (int k = 0; k < m && flat < 0; ++k) {
      const Vec2 a = v[ring[(k + m - 1) % m]], b = v[ring[k]], c = v[ring[(k + 1) % m]];
      if (std::fabs(cross(b - a, c - b)) <= eps) flat = k;
    }
    if (flat >= 0) {  // collinear or spike vertex: drop it, it bounds no area
      ring.erase(ring.begin() + flat);
      continue;
    }
    int best = -1;
    double best_q = -1.0;
    for (int k = 0; k < m; ++k) {
      if (!isEar(m, k)) continue;
      const double q = quality(m, k);
      if (q > best_q) {
        best_q = q;
        best = k;
      }
    }
    if (best < 0) {
      // Not simple (self-intersection) or numerically stuck: clip the most convex corner.
      for (int k = 0; k < m; ++k) {
        const double q = quality(m, k);
        if (q > best_q) {
          best_q = q;
          best = k;
        }
      }
      if (best_q <= 0.0) return tris;
    }
    tris.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
    ring.erase(ring.begin() + best);
  }
  const Vec2 a = v[ring[0]], b = v[ring[1]], c = v[ring[2]];
  if (cross(b - a, c - b) > eps) tris.push_back({ring[0], ring[1], ring[2]});
  return tris;
}

struct ContactChecker::Impl {
  /// One obstacle triangle: which obstacle, the body's anchor (double) and a tight AABB.
  struct Triangle {
    int obstacle;
    Vec2 anchor;
    Aabb box;
    Circle bound;  ///< encloses the triangle: centroid, farthest vertex
    b2Fixture* fixture;
  };
  /// One agent tuple in the flattened per-step array.
  struct Slot {
    int agent;
    Vec2 mid;
    double reach;  ///< the tuple lies in the disc (mid, reach)
    double rmin;
    int cloud_begin;
    int cloud_count;
    Aabb box;
    bool active;
  };
  class FixtureCollector : public b2QueryCallback {
   public:
    std::vector<b2Fixture*>* out = nullptr;
    bool ReportFixture(b2Fixture* f) override {
      out->push_back(f);
      return true;
    }
  };
  struct TreeCollector {
    std::vector<int>* out = nullptr;
    const b2DynamicTree* tree = nullptr;
    bool QueryCallback(int32 proxy) {
      out->push_back(static_cast<int>(reinterpret_cast<std::intptr_t>(tree->GetUserData(proxy))));
      return true;
    }
  };

  std::unique_ptr<b2World> world;
  std::vector<Polygon> obstacles;
  std::vector<Triangle> triangles;
  std::vector<std::vector<int>> obstacle_triangles;

  b2DynamicTree tree;
  std::vector<int32> proxies;  ///< one per slot, reused across checks
  std::vector<b2Vec2> proxy_centres;  ///< tight-AABB centre at the last check, per proxy
  std::vector<Slot> slots;
  std::vector<int> agent_first_slot;  ///< slots of agent i: [first[i], first[i + 1])
  std::vector<Aabb> agent_boxes;
  std::vector<b2Vec2> cloud;
  std::vector<Candidate> pair_cands;
  std::vector<Candidate> obstacle_cands;
  std::vector<int> tree_hits;
  std::vector<b2Fixture*> fixture_hits;

  void build(const std::vector<Polygon>& polys);
  void fillSlots(const std::vector<PlacedShape>& shapes);
  void syncTree();
  b2DistanceProxy proxyOf(const Slot& s) const {
    b2DistanceProxy p;
    p.Set(cloud.data() + s.cloud_begin, s.cloud_count, static_cast<float>(s.rmin));
    return p;
  }
  /// Tuple vs triangle: separation (m) and whether the core overlaps it. The triangle's
  /// b2_polygonRadius skin is excluded (useRadii = false): the triangle core is the obstacle.
  double triangleSeparation(const b2DistanceProxy& agent, Vec2 mid, double rmin,
                            const Triangle& tri, bool* deep) const {
    b2DistanceProxy tp;
    tp.Set(tri.fixture->GetShape(), 0);
    const float d = coreDistance(agent, tp, tri.anchor - mid);
    *deep = d < kDeepCore;
    return *deep ? -rmin : static_cast<double>(d) - rmin;
  }
};

void ContactChecker::Impl::build(const std::vector<Polygon>& polys) {
  obstacles = polys;
  triangles.clear();
  obstacle_triangles.assign(polys.size(), {});
  world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  for (std::size_t o = 0; o < polys.size(); ++o) {
    const Polygon& poly = polys[o];
    if (poly.vertices.size() < 3) continue;
    bool finite = true;
    for (const Vec2& p : poly.vertices) finite = finite && isFinite(p);
    if (!finite) continue;
    const Vec2 anchor = poly.vertices[0];
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position = toB2(anchor);
    b2Body* body = world->CreateBody(&def);
    for (const auto& t : triangulatePolygon(poly)) {
      const Vec2 a = poly.vertices[t[0]], b = poly.vertices[t[1]], c = poly.vertices[t[2]];
      const double area = 0.5 * cross(b - a, c - a);
      const double shortest = std::sqrt(std::min({normSq(b - a), normSq(c - b), normSq(a - c)}));
      if (area < kMinTriangleArea || shortest < kMinTriangleEdge) continue;
      // Vertices relative to the body; narrow-phase offsets come from the double anchor, the
      // body's float position only feeds the broad phase.
      const b2Vec2 pts[3] = {toB2(a - anchor), toB2(b - anchor), toB2(c - anchor)};
      b2PolygonShape shape;
      shape.Set(pts, 3);
      b2FixtureDef fd;
      fd.shape = &shape;
      fd.isSensor = true;
      fd.userData.pointer = static_cast<uintptr_t>(triangles.size());
      Triangle tri;
      tri.obstacle = static_cast<int>(o);
      tri.anchor = anchor;
      tri.box.lo_x = std::min({a.x, b.x, c.x});
      tri.box.lo_y = std::min({a.y, b.y, c.y});
      tri.box.hi_x = std::max({a.x, b.x, c.x});
      tri.box.hi_y = std::max({a.y, b.y, c.y});
      tri.bound.c = (a + b + c) / 3.0;
      tri.bound.r = std::sqrt(std::max({normSq(a - tri.bound.c), normSq(b - tri.bound.c),
                                        normSq(c - tri.bound.c)}));
      tri.fixture = body->CreateFixture(&fd);
      obstacle_triangles[o].push_back(static_cast<int>(triangles.size()));
      triangles.push_back(tri);
    }
  }
}

void ContactChecker::Impl::fillSlots(const std::vector<PlacedShape>& shapes) {
  slots.clear();
  cloud.clear();
  agent_first_slot.clear();
  agent_boxes.clear();
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    agent_first_slot.push_back(static_cast<int>(slots.size()));
    Aabb agent_box{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()};
    for (const Tuple& t : shapes[i].tuples) {
      Slot s;
      s.agent = static_cast<int>(i);
      s.active = finiteTuple(t);
      s.mid = s.active ? tupleMid(t) : Vec2{};
      s.reach = s.active ? 0.5 * std::sqrt(normSq(t.b.c - t.a.c)) + std::max(t.a.r, t.b.r) : 0.0;
      s.cloud_begin = static_cast<int>(cloud.size());
      s.rmin = s.active ? appendTupleCloud(t, s.mid, cloud) : 0.0;
      s.cloud_count = static_cast<int>(cloud.size()) - s.cloud_begin;
      if (s.active) {
        s.box = tupleAabb(t);
        agent_box.lo_x = std::min(agent_box.lo_x, s.box.lo_x);
        agent_box.lo_y = std::min(agent_box.lo_y, s.box.lo_y);
        agent_box.hi_x = std::max(agent_box.hi_x, s.box.hi_x);
        agent_box.hi_y = std::max(agent_box.hi_y, s.box.hi_y);
      } else {
        // Parked far away so Box2D never sees NaN (its asserts are live in Debian's build).
        s.box = {-1e7, -1e7, -1e7 + 1.0, -1e7 + 1.0};
      }
      slots.push_back(s);
    }
    agent_boxes.push_back(agent_box);
  }
  agent_first_slot.push_back(static_cast<int>(slots.size()));
}

void ContactChecker::Impl::syncTree() {
  while (proxies.size() > slots.size()) {
    tree.DestroyProxy(proxies.back());
    proxies.pop_back();
    proxy_centres.pop_back();
  }
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const b2AABB box = slots[k].box.toB2(0.0);
    const b2Vec2 centre = box.GetCenter();
    if (k < proxies.size()) {
      // The true per-step motion: Box2D stretches the fat AABB by 4x this displacement, so a
      // displacement measured from the (already stretched) fat box would grow without bound.
      tree.MoveProxy(proxies[k], box, centre - proxy_centres[k]);
      proxy_centres[k] = centre;
    } else {
      void* user = reinterpret_cast<void*>(static_cast<std::intptr_t>(k));
      proxies.push_back(tree.CreateProxy(box, user));
      proxy_centres.push_back(centre);
    }
  }
}

ContactChecker::ContactChecker(const std::vector<Polygon>& obstacles, double margin)
    : impl_(std::make_unique<Impl>()), margin_(std::max(0.0, margin)) {
  impl_->build(obstacles);
}

ContactChecker::~ContactChecker() = default;

void ContactChecker::setObstacles(const std::vector<Polygon>& obstacles) { impl_->build(obstacles); }

int ContactChecker::obstacleCount() const { return static_cast<int>(impl_->obstacles.size()); }
int ContactChecker::triangleCount() const { return static_cast<int>(impl_->triangles.size()); }

ContactReport ContactChecker::check(const std::vector<PlacedShape>& shapes,
                                    const std::vector<std::int64_t>* ids, double threshold) {
  ContactReport r;
  check(shapes, r, ids, threshold);
  return r;
}

void ContactChecker::check(const std::vector<PlacedShape>& shapes, ContactReport& out,
                           const std::vector<std::int64_t>* ids, double threshold) {
  Impl& m = *impl_;
  out.clear();
  m.fillSlots(shapes);
  m.syncTree();
  auto idOf = [&](int i) -> std::int64_t {
    return ids && static_cast<std::size_t>(i) < ids->size() ? (*ids)[i] : -1;
  };
  const int n_agents = static_cast<int>(shapes.size());

  // Broad phase, agent-agent: one tree query per agent (its tuples' box + margin); tuple pairs
  // of different agents whose AABBs come within the margin become candidates.
  m.pair_cands.clear();
  Impl::TreeCollector tc;
  tc.out = &m.tree_hits;
  tc.tree = &m.tree;
  for (int i = 0; i < n_agents; ++i) {
    const int s_begin = m.agent_first_slot[i], s_end = m.agent_first_slot[i + 1];
    if (!(m.agent_boxes[i].lo_x <= m.agent_boxes[i].hi_x)) continue;  // no finite tuple
    m.tree_hits.clear();
    m.tree.Query(&tc, m.agent_boxes[i].toB2(margin_));
    for (int j : m.tree_hits) {
      const Impl::Slot& t = m.slots[j];
      if (!t.active || t.agent <= i) continue;
      for (int k = s_begin; k < s_end; ++k) {
        const Impl::Slot& s = m.slots[k];
        // Tree boxes are fat and history-dependent; the exact filter keeps results history-free.
        if (!s.active || !s.box.overlaps(t.box, margin_)) continue;
        m.pair_cands.push_back({i, t.agent, std::sqrt(normSq(t.mid - s.mid)) - s.reach - t.reach, k, j});
      }
    }
  }
  // Narrow phase per agent pair, tuple pairs by increasing lower bound: a pair whose bound is
  // positive and not below the best separation found cannot lower it (pairs whose bounding
  // discs overlap are always evaluated, so `deep` sees every core overlap).
  std::sort(m.pair_cands.begin(), m.pair_cands.end());
  for (std::size_t i = 0; i < m.pair_cands.size();) {
    const int a = m.pair_cands[i].a, b = m.pair_cands[i].b;
    double sep = std::numeric_limits<double>::infinity();
    bool deep = false;
    for (; i < m.pair_cands.size() && m.pair_cands[i].a == a && m.pair_cands[i].b == b; ++i) {
      const Candidate& c = m.pair_cands[i];
      if (c.lower_bound >= sep && c.lower_bound > 0.0) continue;
      const Impl::Slot& s = m.slots[c.first];
      const Impl::Slot& t = m.slots[c.second];
      const float d = coreDistance(m.proxyOf(s), m.proxyOf(t), t.mid - s.mid);
      const bool core_overlap = d < kDeepCore;
      deep = deep || core_overlap;
      sep = std::min(sep, core_overlap ? -(s.rmin + t.rmin)
                                       : static_cast<double>(d) - s.rmin - t.rmin);
    }
    ++out.candidate_pairs;
    double depth = 0.0;
    double signed_sep = sep;
    if (sep <= 0.0 || deep) {
      depth = shapePenetrationDepth(shapes[a], shapes[b]);
      if (deep) signed_sep = std::min(sep, -depth);
    }
    if (signed_sep < out.min_separation) {
      out.min_separation = signed_sep;
      out.min_separation_a = a;
      out.min_separation_b = b;
    }
    if (sep < -threshold || (deep && depth > threshold)) {
      PairContact c;
      c.a = a;
      c.b = b;
      c.id_a = idOf(a);
      c.id_b = idOf(b);
      c.separation = sep;
      c.depth = depth;
      c.deep = deep;
      out.agent_pairs.push_back(c);
    }
  }

  // Agent-obstacle: the b2World's broadphase finds triangle fixtures near each agent.
  m.obstacle_cands.clear();
  if (!m.triangles.empty()) {
    Impl::FixtureCollector fc;
    fc.out = &m.fixture_hits;
    for (int i = 0; i < n_agents; ++i) {
      if (!(m.agent_boxes[i].lo_x <= m.agent_boxes[i].hi_x)) continue;
      m.fixture_hits.clear();
      m.world->QueryAABB(&fc, m.agent_boxes[i].toB2(margin_));
      for (b2Fixture* f : m.fixture_hits) {
        const int ti = static_cast<int>(f->GetUserData().pointer);
        const Impl::Triangle& tri = m.triangles[ti];
        for (int k = m.agent_first_slot[i]; k < m.agent_first_slot[i + 1]; ++k) {
          const Impl::Slot& s = m.slots[k];
          if (!s.active || !s.box.overlaps(tri.box, margin_)) continue;
          m.obstacle_cands.push_back(
              {i, tri.obstacle, std::sqrt(normSq(tri.bound.c - s.mid)) - s.reach - tri.bound.r, k, ti});
        }
      }
    }
  }
  std::sort(m.obstacle_cands.begin(), m.obstacle_cands.end());
  for (std::size_t i = 0; i < m.obstacle_cands.size();) {
    const int a = m.obstacle_cands[i].a, o = m.obstacle_cands[i].b;
    double sep = std::numeric_limits<double>::infinity();
    bool deep = false;
    for (; i < m.obstacle_cands.size() && m.obstacle_cands[i].a == a && m.obstacle_cands[i].b == o;
         ++i) {
      const Candidate& c = m.obstacle_cands[i];
      if (c.lower_bound >= sep && c.lower_bound > 0.0) continue;
      const Impl::Slot& s = m.slots[c.first];
      bool core_overlap = false;
      sep = std::min(sep, m.triangleSeparation(m.proxyOf(s), s.mid, s.rmin, m.triangles[c.second],
                                               &core_overlap));
      deep = deep || core_overlap;
    }
    double depth = 0.0;
    double signed_sep = sep;
    if (sep <= 0.0 || deep) {
      depth = std::max(0.0, -shapePolygonSignedDistance(shapes[a], m.obstacles[o]));
      if (deep) signed_sep = std::min(sep, -depth);
    }
    out.min_obstacle_separation = std::min(out.min_obstacle_separation, signed_sep);
    if (sep < -threshold || (deep && depth > threshold)) {
      ObstacleContact c;
      c.agent = a;
      c.obstacle = o;
      c.agent_id = idOf(a);
      c.separation = sep;
      c.depth = depth;
      c.deep = deep;
      c.inside = deep && shapeInsidePolygon(shapes[a], m.obstacles[o]);
      out.obstacle_hits.push_back(c);
    }
  }
}

double ContactChecker::pairSeparation(const PlacedShape& a, const PlacedShape& b, bool* deep) {
  std::vector<b2Vec2> ca, cb;
  double best = std::numeric_limits<double>::infinity();
  bool any_deep = false;
  for (const Tuple& p : a.tuples) {
    if (!finiteTuple(p)) continue;
    ca.clear();
    const Vec2 ma = tupleMid(p);
    const double ra = appendTupleCloud(p, ma, ca);
    b2DistanceProxy pa;
    pa.Set(ca.data(), static_cast<int32>(ca.size()), static_cast<float>(ra));
    for (const Tuple& q : b.tuples) {
      if (!finiteTuple(q)) continue;
      cb.clear();
      const Vec2 mb = tupleMid(q);
      const double rb = appendTupleCloud(q, mb, cb);
      b2DistanceProxy pb;
      pb.Set(cb.data(), static_cast<int32>(cb.size()), static_cast<float>(rb));
      const float d = coreDistance(pa, pb, mb - ma);
      const bool dp = d < kDeepCore;
      any_deep = any_deep || dp;
      best = std::min(best, dp ? -(ra + rb) : static_cast<double>(d) - ra - rb);
    }
  }
  if (deep) *deep = any_deep;
  return best;
}

double ContactChecker::obstacleSeparation(const PlacedShape& a, int obstacle, bool* deep) const {
  if (obstacle < 0 || obstacle >= obstacleCount())
    throw std::out_of_range("ContactChecker::obstacleSeparation: obstacle index");
  std::vector<b2Vec2> ca;
  double best = std::numeric_limits<double>::infinity();
  bool any_deep = false;
  for (const Tuple& p : a.tuples) {
    if (!finiteTuple(p)) continue;
    ca.clear();
    const Vec2 ma = tupleMid(p);
    const double ra = appendTupleCloud(p, ma, ca);
    b2DistanceProxy pa;
    pa.Set(ca.data(), static_cast<int32>(ca.size()), static_cast<float>(ra));
    for (int ti : impl_->obstacle_triangles[obstacle]) {
      bool dp = false;
      best = std::min(best, impl_->triangleSeparation(pa, ma, ra, impl_->triangles[ti], &dp));
      any_deep = any_deep || dp;
    }
  }
  if (deep) *deep = any_deep;
  return best;
}

}  // namespace arvo
