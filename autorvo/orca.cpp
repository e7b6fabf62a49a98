#include "autorvo/orca.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "autorvo/neighbours.hpp"

namespace arvo {

namespace {

// Lines whose directions' cross product is below this count as parallel (unit directions).
constexpr double kParallelEps = 1e-9;
// Slack for "this obstacle's VO is already covered" (m/s).
constexpr double kCoveredEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

// > 0 when v is on the forbidden (right) side of the line.
double violation(const OrcaLine& line, Vec2 v) { return cross(line.direction, line.point - v); }

double distSqPointSegment(Vec2 a, Vec2 b, Vec2 x) {
  const Vec2 ab = b - a;
  const double len_sq = normSq(ab);
  double s = len_sq > 0.0 ? dot(x - a, ab) / len_sq : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return normSq(x - (a + s * ab));
}

// Tangent directions from the origin of the agent to a disk of radius r about `rel` (the
// relative position of the disk centre), |rel| > r. Left/right as seen from the agent.
Vec2 leftTangent(Vec2 rel, double r) {
  const double dist_sq = normSq(rel);
  const double leg = std::sqrt(std::max(0.0, dist_sq - r * r));
  return Vec2{rel.x * leg - rel.y * r, rel.x * r + rel.y * leg} / dist_sq;
}
Vec2 rightTangent(Vec2 rel, double r) {
  const double dist_sq = normSq(rel);
  const double leg = std::sqrt(std::max(0.0, dist_sq - r * r));
  return Vec2{rel.x * leg + rel.y * r, -rel.x * r + rel.y * leg} / dist_sq;
}

// Unit vector along v, or `fallback` when v has no direction.
Vec2 unitOr(Vec2 v, Vec2 fallback) {
  const double n = norm(v);
  return n > 1e-12 ? v / n : fallback;
}

}  // namespace

int appendObstacle(const Polygon& poly, std::vector<OrcaObstacleVertex>& out) {
  // Drop repeated vertices (zero-length edges have no direction).
  std::vector<Vec2> pts;
  pts.reserve(poly.vertices.size());
  for (Vec2 p : poly.vertices)
    if (pts.empty() || p != pts.back()) pts.push_back(p);
  while (pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
  if (pts.size() < 2) return -1;

  if (pts.size() > 2) {
    double twice_area = 0.0;
    for (std::size_t k = 0; k < pts.size(); ++k)
      twice_area += cross(pts[k], pts[(k + 1) % pts.size()]);
    if (twice_area < 0.0) std::reverse(pts.begin(), pts.end());
  }

  const int first = static_cast<int>(out.size());
  const int n = static_cast<int>(pts.size());
  for (int k = 0; k < n; ++k) {
    const int next = (k + 1) % n;
    const int prev = (k + n - 1) % n;
    OrcaObstacleVertex v;
    v.point = pts[k];
    v.unit_dir = normalized(pts[next] - pts[k]);
    // A two-vertex obstacle is a segment: both ends are convex.
    v.convex = n == 2 || cross(pts[k] - pts[prev], pts[next] - pts[k]) >= 0.0;
    v.next = first + next;
    v.prev = first + prev;
    out.push_back(v);
  }
  return first;
}

OrcaLine orcaAgentLine(const OrcaDisk& self, const OrcaDisk& other, double time_horizon,
                       double time_step) {
  const Vec2 rel_pos = other.position - self.position;
  const Vec2 rel_vel = self.velocity - other.velocity;
  const double dist_sq = normSq(rel_pos);
  const double combined = self.radius + other.radius;
  const double combined_sq = combined * combined;

  OrcaLine line;
  Vec2 u;
  if (dist_sq > combined_sq) {
    const double inv_tau = 1.0 / time_horizon;
    // w: relative velocity seen from the centre of the cut-off disk.
    const Vec2 w = rel_vel - inv_tau * rel_pos;
    const double w_len_sq = normSq(w);
    const double w_dot_p = dot(w, rel_pos);
    if (w_dot_p < 0.0 && w_dot_p * w_dot_p > combined_sq * w_len_sq) {
      // Closest boundary point lies on the cut-off circle.
      const double w_len = std::sqrt(w_len_sq);
      const Vec2 unit_w = w / w_len;
      line.direction = Vec2{unit_w.y, -unit_w.x};
      u = (combined * inv_tau - w_len) * unit_w;
    } else {
      // Closest boundary point lies on a leg of the cone.
      line.direction = cross(rel_pos, w) > 0.0 ? leftTangent(rel_pos, combined)
                                               : -rightTangent(rel_pos, combined);
      u = dot(rel_vel, line.direction) * line.direction - rel_vel;
    }
  } else {
    // Already overlapping: resolve within one step (cut-off disk at p/dt).
    const double inv_dt = 1.0 / time_step;
    const Vec2 w = rel_vel - inv_dt * rel_pos;
    const double w_len = norm(w);
    // w == 0 has no direction: push straight away from the other disk.
    const Vec2 unit_w = w_len > 1e-12 ? w / w_len : unitOr(-rel_pos, Vec2{1.0, 0.0});
    line.direction = Vec2{unit_w.y, -unit_w.x};
    u = (combined * inv_dt - w_len) * unit_w;
  }
  line.point = self.velocity + 0.5 * u;
  return line;
}

std::size_t orcaObstacleLines(const OrcaDisk& self, const std::vector<OrcaObstacleVertex>& vertices,
                              const int* edges, std::size_t edge_count,
                              double obstacle_time_horizon, std::vector<OrcaLine>& lines) {
  const std::size_t start = lines.size();
  const double inv_tau = 1.0 / obstacle_time_horizon;
  const double r = self.radius;
  const double r_sq = r * r;
  const Vec2 vel = self.velocity;

  for (std::size_t e = 0; e < edge_count; ++e) {
    int k1 = edges[e];
    int k2 = vertices[k1].next;
    const Vec2 rel1 = vertices[k1].point - self.position;
    const Vec2 rel2 = vertices[k2].point - self.position;

    // Skip an edge whose truncated VO lies wholly behind an obstacle line already found: both
    // end disks (scaled by 1/tau) are on the forbidden side of it.
    bool covered = false;
    for (std::size_t j = start; j < lines.size() && !covered; ++j) {
      const OrcaLine& l = lines[j];
      covered = cross(inv_tau * rel1 - l.point, l.direction) - inv_tau * r >= -kCoveredEps &&
                cross(inv_tau * rel2 - l.point, l.direction) - inv_tau * r >= -kCoveredEps;
    }
    if (covered) continue;

    const double dist_sq1 = normSq(rel1);
    const double dist_sq2 = normSq(rel2);
    const Vec2 edge_vec = vertices[k2].point - vertices[k1].point;
    // s: where the agent projects onto the edge (0 at k1, 1 at k2).
    const double s = dot(-rel1, edge_vec) / normSq(edge_vec);
    const double dist_sq_line = normSq(-rel1 - s * edge_vec);

    // Already touching the obstacle: forbid any velocity towards it (point at the origin).
    if (s < 0.0 && dist_sq1 <= r_sq) {
      if (vertices[k1].convex)
        lines.push_back({Vec2{0.0, 0.0}, unitOr(perp(rel1), -vertices[k1].unit_dir)});
      continue;
    }
    if (s > 1.0 && dist_sq2 <= r_sq) {
      // A concave end, or one the next edge handles, adds nothing here.
      if (vertices[k2].convex && cross(rel2, vertices[k2].unit_dir) >= 0.0)
        lines.push_back({Vec2{0.0, 0.0}, unitOr(perp(rel2), -vertices[k1].unit_dir)});
      continue;
    }
    if (s >= 0.0 && s <= 1.0 && dist_sq_line <= r_sq) {
      lines.push_back({Vec2{0.0, 0.0}, -vertices[k1].unit_dir});
      continue;
    }

    // Not touching: the VO is bounded by two legs and the cut-off (edge / tau, radius r / tau).
    Vec2 left_leg, right_leg;
    if (s < 0.0 && dist_sq_line <= r_sq) {
      // Seen so obliquely that the k1 end alone shapes the VO.
      if (!vertices[k1].convex) continue;
      k2 = k1;
      left_leg = leftTangent(rel1, r);
      right_leg = rightTangent(rel1, r);
    } else if (s > 1.0 && dist_sq_line <= r_sq) {
      if (!vertices[k2].convex) continue;
      k1 = k2;
      left_leg = leftTangent(rel2, r);
      right_leg = rightTangent(rel2, r);
    } else {
      // At a concave end the leg continues the edge itself.
      left_leg = vertices[k1].convex ? leftTangent(rel1, r) : -vertices[k1].unit_dir;
      right_leg = vertices[k2].convex ? rightTangent(rel2, r) : vertices[k1].unit_dir;
    }

    // A leg pointing into the neighbouring edge is replaced by that edge's direction; that
    // edge's own line then covers it ("foreign" leg: projecting onto it adds no line).
    const OrcaObstacleVertex& left_neighbour = vertices[vertices[k1].prev];
    bool left_foreign = false, right_foreign = false;
    if (vertices[k1].convex && cross(left_leg, -left_neighbour.unit_dir) >= 0.0) {
      left_leg = -left_neighbour.unit_dir;
      left_foreign = true;
    }
    if (vertices[k2].convex && cross(right_leg, vertices[k2].unit_dir) <= 0.0) {
      right_leg = vertices[k2].unit_dir;
      right_foreign = true;
    }

    const Vec2 left_cutoff = inv_tau * (vertices[k1].point - self.position);
    const Vec2 right_cutoff = inv_tau * (vertices[k2].point - self.position);
    const Vec2 cutoff_vec = right_cutoff - left_cutoff;
    const bool single_vertex = k1 == k2;
    const double t =
        single_vertex ? 0.5 : dot(vel - left_cutoff, cutoff_vec) / normSq(cutoff_vec);
    const double t_left = dot(vel - left_cutoff, left_leg);
    const double t_right = dot(vel - right_cutoff, right_leg);

    // Velocity projects onto one of the cut-off end circles.
    if ((t < 0.0 && t_left < 0.0) || (single_vertex && t_left < 0.0 && t_right < 0.0)) {
      const Vec2 unit_w = unitOr(vel - left_cutoff, unitOr(-left_cutoff, Vec2{1.0, 0.0}));
      lines.push_back({left_cutoff + r * inv_tau * unit_w, Vec2{unit_w.y, -unit_w.x}});
      continue;
    }
    if (t > 1.0 && t_right < 0.0) {
      const Vec2 unit_w = unitOr(vel - right_cutoff, unitOr(-right_cutoff, Vec2{1.0, 0.0}));
      lines.push_back({right_cutoff + r * inv_tau * unit_w, Vec2{unit_w.y, -unit_w.x}});
      continue;
    }

    // Otherwise the nearest of the cut-off segment, the left leg and the right leg.
    const double d_cutoff = (t < 0.0 || t > 1.0 || single_vertex)
                                ? kInf
                                : normSq(vel - (left_cutoff + t * cutoff_vec));
    const double d_left = t_left < 0.0 ? kInf : normSq(vel - (left_cutoff + t_left * left_leg));
    const double d_right =
        t_right < 0.0 ? kInf : normSq(vel - (right_cutoff + t_right * right_leg));

    if (d_cutoff <= d_left && d_cutoff <= d_right) {
      const Vec2 dir = -vertices[k1].unit_dir;
      lines.push_back({left_cutoff + r * inv_tau * perp(dir), dir});
    } else if (d_left <= d_right) {
      if (left_foreign) continue;
      lines.push_back({left_cutoff + r * inv_tau * perp(left_leg), left_leg});
    } else {
      if (right_foreign) continue;
      const Vec2 dir = -right_leg;
      lines.push_back({right_cutoff + r * inv_tau * perp(dir), dir});
    }
  }
  return lines.size() - start;
}

void collectObstacleEdges(Vec2 position, double range,
                          const std::vector<OrcaObstacleVertex>& vertices, int first, int count,
                          std::vector<int>& edges) {
  const std::size_t begin = edges.size();
  const double range_sq = range * range;
  for (int k = first; k < first + count; ++k) {
    const Vec2 a = vertices[k].point;
    const Vec2 b = vertices[vertices[k].next].point;
    // Only edges whose outer side faces the agent (the obstacle lies on their left).
    if (cross(b - a, position - a) >= 0.0) continue;
    if (distSqPointSegment(a, b, position) < range_sq) edges.push_back(k);
  }
  std::sort(edges.begin() + static_cast<std::ptrdiff_t>(begin), edges.end(),
            [&](int ka, int kb) {
              const double da = distSqPointSegment(
                  vertices[ka].point, vertices[vertices[ka].next].point, position);
              const double db = distSqPointSegment(
                  vertices[kb].point, vertices[vertices[kb].next].point, position);
              return da != db ? da < db : ka < kb;
            });
}

bool linearProgram1(const std::vector<OrcaLine>& lines, std::size_t line_no, double max_speed,
                    Vec2 opt, bool direction_opt, Vec2& result) {
  const OrcaLine& line = lines[line_no];
  const double p_dot_d = dot(line.point, line.direction);
  const double discriminant = p_dot_d * p_dot_d + max_speed * max_speed - normSq(line.point);
  // The line misses the speed disk.
  if (discriminant < 0.0) return false;
  const double root = std::sqrt(discriminant);
  double t_left = -p_dot_d - root;
  double t_right = -p_dot_d + root;

  for (std::size_t j = 0; j < line_no; ++j) {
    const double den = cross(line.direction, lines[j].direction);
    const double num = cross(lines[j].direction, line.point - lines[j].point);
    if (std::fabs(den) <= kParallelEps) {
      // Parallel: either line j excludes all of line i, or it constrains nothing.
      if (num < 0.0) return false;
      continue;
    }
    const double t = num / den;
    if (den >= 0.0)
      t_right = std::min(t_right, t);
    else
      t_left = std::max(t_left, t);
    if (t_left > t_right) return false;
  }

  if (direction_opt) {
    result = line.point + (dot(opt, line.direction) > 0.0 ? t_right : t_left) * line.direction;
  } else {
    const double t = std::clamp(dot(line.direction, opt - line.point), t_left, t_right);
    result = line.point + t * line.direction;
  }
  return true;
}

std::size_t linearProgram2(const std::vector<OrcaLine>& lines, double max_speed, Vec2 opt,
                           bool direction_opt, Vec2& result) {
  if (direction_opt)
    result = opt * max_speed;  // opt is a unit direction here
  else if (normSq(opt) > max_speed * max_speed)
    result = normalized(opt) * max_speed;
  else
    result = opt;

  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (violation(lines[i], result) > 0.0) {
      const Vec2 previous = result;
      if (!linearProgram1(lines, i, max_speed, opt, direction_opt, result)) {
        result = previous;
        return i;
      }
    }
  }
  return lines.size();
}

void linearProgram3(const std::vector<OrcaLine>& lines, std::size_t obstacle_lines,
                    std::size_t begin_line, double max_speed, Vec2& result,
                    std::vector<OrcaLine>& scratch) {
  double worst = 0.0;  // largest violation of the agent lines so far
  for (std::size_t i = begin_line; i < lines.size(); ++i) {
    if (violation(lines[i], result) <= worst) continue;
    // Lines where line i's violation equals line j's; obstacle lines stay as they are.
    scratch.assign(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(obstacle_lines));
    for (std::size_t j = obstacle_lines; j < i; ++j) {
      OrcaLine projected;
      const double det = cross(lines[i].direction, lines[j].direction);
      if (std::fabs(det) <= kParallelEps) {
        // Parallel and same way: line j is never the binding one; opposite: meet halfway.
        if (dot(lines[i].direction, lines[j].direction) > 0.0) continue;
        projected.point = 0.5 * (lines[i].point + lines[j].point);
      } else {
        projected.point =
            lines[i].point +
            (cross(lines[j].direction, lines[i].point - lines[j].point) / det) * lines[i].direction;
      }
      projected.direction = normalized(lines[j].direction - lines[i].direction);
      scratch.push_back(projected);
    }
    const Vec2 previous = result;
    // Push as far as possible along line i's inward normal.
    const Vec2 inward{-lines[i].direction.y, lines[i].direction.x};
    if (linearProgram2(scratch, max_speed, inward, true, result) < scratch.size()) {
      // Only rounding can make this fail (the previous result is feasible): keep it.
      result = previous;
    }
    worst = violation(lines[i], result);
  }
}

Vec2 orcaVelocity(const OrcaDisk& self, Vec2 preferred_velocity, const OrcaSettings& settings,
                  const OrcaDisk* neighbours, std::size_t neighbour_count,
                  const std::vector<OrcaObstacleVertex>& obstacle_vertices, const int* edges,
                  std::size_t edge_count, OrcaScratch& scratch) {
  scratch.lines.clear();
  const std::size_t obstacle_lines =
      edge_count > 0 ? orcaObstacleLines(self, obstacle_vertices, edges, edge_count,
                                         settings.obstacle_time_horizon, scratch.lines)
                     : 0;
  for (std::size_t j = 0; j < neighbour_count; ++j)
    scratch.lines.push_back(
        orcaAgentLine(self, neighbours[j], settings.time_horizon, settings.time_step));

  Vec2 result;
  const std::size_t failed =
      linearProgram2(scratch.lines, settings.max_speed, preferred_velocity, false, result);
  if (failed < scratch.lines.size())
    linearProgram3(scratch.lines, obstacle_lines, failed, settings.max_speed, result,
                   scratch.projected);
  return result;
}

Vec2 preferredVelocityToGoal(Vec2 position, Vec2 goal, double speed, double slowdown_distance) {
  const Vec2 to_goal = goal - position;
  return preferredVelocityAlong(to_goal, norm(to_goal), speed, slowdown_distance);
}

Vec2 preferredVelocityAlong(Vec2 to_goal, double dist, double speed, double slowdown_distance) {
  if (!(dist > 1e-9) || !(speed > 0.0)) return Vec2{0.0, 0.0};
  double s = speed;
  if (slowdown_distance > 0.0 && dist < slowdown_distance) s *= dist / slowdown_distance;
  return to_goal * (s / dist);
}

namespace {

// "orca.*", declared once with the field each fills (defaults: the initialisers).
struct OrcaParams {
  double time_horizon = 2.0;           ///< s, tau for agent pairs
  double obstacle_time_horizon = 1.0;  ///< s, tau for static obstacles
  double neighbour_dist = 10.0;        ///< m, bounding-circle gap of a neighbour
  int max_neighbours = 10;             ///< nearest agents that constrain the velocity
  double speed_factor = 0.5;           ///< preferred speed / v_max when the agent sets none
  double slowdown_distance = 2.0;      ///< m, the preferred speed falls to 0 over this
  bool pivot_disks = false;            ///< disks about the pose origin, not the footprint centre
};

const ParamFields<OrcaParams>& orcaFields() {
  using P = OrcaParams;
  static const ParamFields<OrcaParams> fields = ParamFields<OrcaParams>()
      .real("orca.time_horizon", &P::time_horizon, 0.1, 20.0, "s",
            "ORCA time horizon tau for agent pairs")
      .real("orca.obstacle_time_horizon", &P::obstacle_time_horizon, 0.1, 20.0, "s",
            "ORCA time horizon for static obstacles")
      .real("orca.neighbour_dist", &P::neighbour_dist, 0.0, 100.0, "m",
            "agents whose bounding-circle gap is within this distance are neighbours")
      .integer("orca.max_neighbours", &P::max_neighbours, 0, 100,
               "at most this many nearest agents constrain the velocity")
      .real("orca.speed_factor", &P::speed_factor, 0.0, 1.0, "1",
            "preferred speed as a fraction of the type's v_max (when the agent sets none)")
      .real("orca.slowdown_distance", &P::slowdown_distance, 0.0, 50.0, "m",
            "the preferred speed falls linearly to zero over this last distance to the goal")
      .choice("orca.disk_centre", &P::pivot_disks, {"footprint", "pivot"}, 1,
              "footprint: type bounding disk about the footprint centre (spec 3.3); pivot: disk "
              "about the pose origin covering the shape at every heading");
  return fields;
}

}  // namespace

std::vector<ParamSpec> orcaParamSpecs() { return orcaFields().specs(); }

namespace {

// ORCA's neighbours: the K agents nearest by bounding-circle gap (the centre distance as
// sqrt of its square, minus both radii; ties by id) within the range, nearest first, then the
// obstacles in range. RVO2 ranks by squared centre distance; with radii that differ the gap
// is the generalisation. Kept sorted while they are found (RVO2's insertAgentNeighbor), and the
// search range shrinks to the K-th gap, so most candidates cost one squared distance.
class NearestAgents {
 public:
  void reset(int k_max, double range) {
    limit_ = k_max > 0 ? static_cast<std::size_t>(k_max) : std::numeric_limits<std::size_t>::max();
    range_ = range;
    cut_ = range;
    count_ = 0;
  }
  // No entry with a larger gap can enter.
  double cut() const { return cut_; }
  // Centre distance beyond which an agent of radius r_self + r_other cannot enter, with a
  // slack that leaves every case rounding could decide to the exact test in offer().
  double outerDistance(double combined) const {
    const double lim = cut_ + combined;
    return lim + 4e-9 * (1.0 + std::abs(lim));
  }
  void offer(int j, AgentId id, double gap) {
    if (gap > range_) return;
    std::size_t k = count_;
    if (count_ < limit_) {
      if (count_ == found_.size()) found_.emplace_back();
      ++count_;
    } else {
      if (!nearer(gap, id, found_[count_ - 1])) return;
      --k;
    }
    for (; k > 0 && nearer(gap, id, found_[k - 1]); --k) found_[k] = found_[k - 1];
    // Field by field, no Entry temporary (measured neutral, docs/performance.md).
    found_[k].gap = gap;
    found_[k].id = id;
    found_[k].index = j;
    if (count_ == limit_) cut_ = found_[count_ - 1].gap;
  }
  std::size_t size() const { return count_; }
  /// snap.agents index of the k-th nearest.
  int index(std::size_t k) const { return found_[k].index; }

 private:
  struct Entry {
    double gap;
    AgentId id;
    int index;
  };
  static bool nearer(double gap, AgentId id, const Entry& b) {
    return gap != b.gap ? gap < b.gap : id < b.id;
  }
  std::size_t limit_ = 0;  // K, or no limit (k_max < 0; 0 is the caller's: no agents)
  std::size_t count_ = 0;
  double range_ = 0.0, cut_ = 0.0;
  std::vector<Entry> found_;  // [0, count_) sorted nearest first; capacity kept between calls
};

// Bounding circle of agent j as the spatial index sees it (falls back to the placed shape).
Circle boundOf(const Snapshot& snap, std::size_t j) {
  if (snap.index != nullptr && j < snap.index->items().size()) return snap.index->items()[j];
  if (snap.shapes != nullptr && j < snap.shapes->size()) return (*snap.shapes)[j].bound;
  return Circle{};
}

// Inlined into the scan: most agents cost one squared distance here (a call each was 16 % of
// ORCA's step at 100 agents).
[[gnu::always_inline]] inline void offerAgent(const Circle& self, const Circle& other, int j, AgentId id,
                       NearestAgents& nearest) {
  const Vec2 d = other.c - self.c;
  const double d2 = d.x * d.x + d.y * d.y;
  const double outer = nearest.outerDistance(self.r + other.r);
  if (outer < 0.0 || d2 > outer * outer) return;
  nearest.offer(j, id, std::sqrt(d2) - self.r - other.r);
}

void appendObstacles(const Snapshot& snap, const Circle& self, double obstacle_range,
                     std::vector<Neighbour>& out) {
  if (snap.obstacles == nullptr || obstacle_range < 0.0) return;
  const std::vector<Polygon>& polys = *snap.obstacles;
  for (std::size_t k = 0; k < polys.size(); ++k) {
    if (polys[k].vertices.empty()) continue;
    const double gap = polygonSignedDistance(polys[k], self.c) - self.r;
    if (gap <= obstacle_range) out.push_back({Neighbour::Kind::Obstacle, static_cast<int>(k), gap});
  }
}

// The same agents without a prepared grid (a snapshot prepare() did not see, e.g. the
// inspector's): the candidates from the world's spatial index, or every agent.
void orcaAgentsUnprepared(const Snapshot& snap, std::size_t i, double agent_range, int k_max,
                          NearestAgents& nearest) {
  nearest.reset(k_max, agent_range);
  if (snap.agents == nullptr || i >= snap.agents->size() || k_max == 0 || agent_range < 0.0) return;
  const std::vector<Agent>& agents = *snap.agents;
  const Circle self = boundOf(snap, i);
  thread_local std::vector<int> candidates;
  candidates.clear();
  if (snap.index != nullptr && snap.index->items().size() == agents.size())
    snap.index->query(self.c, agent_range + self.r + 1e-6 * (1.0 + agent_range + self.r),
                      candidates);
  else
    for (std::size_t j = 0; j < agents.size(); ++j) candidates.push_back(static_cast<int>(j));
  for (int j : candidates)
    if (j >= 0 && static_cast<std::size_t>(j) != i && static_cast<std::size_t>(j) < agents.size())
      offerAgent(self, boundOf(snap, static_cast<std::size_t>(j)), j,
                 agents[static_cast<std::size_t>(j)].id, nearest);
}

// The prepared search: a uniform grid over the snapshot's bounding circles, cells sized to the
// agents' spacing, scanned in rings round the agent's own cell until no farther ring can hold
// an agent nearer than the K-th found (RVO2's kd-tree shrinks its range the same way).
class NeighbourGrid {
 public:
  // Returns false (grid unusable: the caller takes the unprepared path) for non-finite bounds.
  bool build(const Snapshot& snap, double agent_range) {
    ok_ = false;
    agents_ = snap.agents;
    step_ = snap.step;
    time_ = snap.time;
    if (snap.agents == nullptr || !(agent_range >= 0.0) || !std::isfinite(agent_range)) return false;
    const std::size_t n = snap.agents->size();
    if (n == 0) return false;
    bounds_.resize(n);
    max_r_ = 0.0;
    Vec2 lo{kInf, kInf}, hi{-kInf, -kInf};
    for (std::size_t j = 0; j < n; ++j) {
      const Circle b = boundOf(snap, j);
      if (!isFinite(b.c) || !std::isfinite(b.r) || b.r < 0.0) return false;
      bounds_[j] = b;
      max_r_ = std::max(max_r_, b.r);
      lo = {std::min(lo.x, b.c.x), std::min(lo.y, b.c.y)};
      hi = {std::max(hi.x, b.c.x), std::max(hi.y, b.c.y)};
    }
    // About kAgentsPerCell agents per cell at the mean spacing; never wider than half the
    // query reach (more cells than that gain nothing) and within the cell budget.
    const double area = (hi.x - lo.x) * (hi.y - lo.y);
    const double spacing = std::sqrt(area / static_cast<double>(n));
    cell_ = std::min(kCellPerSpacing * spacing, 0.5 * (agent_range + 2.0 * max_r_));
    cell_ = std::max(cell_, 1e-3);
    const double budget = 4.0 * static_cast<double>(n) + 1024.0;
    double cx = 0.0, cy = 0.0;
    for (;;) {
      cx = std::floor((hi.x - lo.x) / cell_) + 1.0;
      cy = std::floor((hi.y - lo.y) / cell_) + 1.0;
      if (cx * cy <= budget) break;
      cell_ *= 2.0;
    }
    nx_ = static_cast<int>(cx);
    ny_ = static_cast<int>(cy);
    origin_ = lo;
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    cell_of_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      cell_of_[j] = cellIndex(bounds_[j].c);
      ++start_[static_cast<std::size_t>(cell_of_[j]) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t j = 0; j < n; ++j)
      items_[static_cast<std::size_t>(fill_[cell_of_[j]]++)] = {bounds_[j], (*snap.agents)[j].id,
                                                                static_cast<int>(j)};
    ok_ = true;
    return true;
  }

  bool validFor(const Snapshot& snap) const {
    return ok_ && snap.agents == agents_ && snap.step == step_ && snap.time == time_ &&
           snap.agents->size() == bounds_.size();
  }

  // orcaAgentsUnprepared(snap, i, ...) for a snapshot validFor().
  void findAgents(std::size_t i, double agent_range, int k_max, NearestAgents& nearest) const {
    nearest.reset(k_max, agent_range);
    const Circle self = bounds_[i];
    if (k_max == 0 || !(agent_range >= 0.0)) return;
    const int xc = coord(self.c.x, origin_.x, nx_), yc = coord(self.c.y, origin_.y, ny_);
    const int rings = std::max({xc, nx_ - 1 - xc, yc, ny_ - 1 - yc});
    const double slack = 1e-6 * (1.0 + agent_range + self.r + max_r_);
    // The agents of items_[begin, end) (cells in a row are contiguous there).
    const auto scan = [&](int begin, int end) {
      for (int k = begin; k < end; ++k) {
        const Item& it = items_[static_cast<std::size_t>(k)];
        if (static_cast<std::size_t>(it.index) != i)
          offerAgent(self, it.bound, it.index, it.id, nearest);
      }
    };
    // Rings 0 and 1, which are scanned whole: the 3 x 3 block, one span per row.
    const int bx0 = std::max(0, xc - 1), bx1 = std::min(nx_ - 1, xc + 1);
    for (int y = std::max(0, yc - 1); y <= std::min(ny_ - 1, yc + 1); ++y)
      scan(start_[y * nx_ + bx0], start_[y * nx_ + bx1 + 1]);
    // Farther rings, until none can hold an agent nearer than the K-th found.
    for (int ring = 2; ring <= rings; ++ring) {
      // Every centre in this ring lies at least (ring - 1) cells from the agent's.
      if ((ring - 1) * cell_ > nearest.cut() + self.r + max_r_ + slack) break;
      const int x_lo = std::max(0, xc - ring), x_hi = std::min(nx_ - 1, xc + ring);
      for (int y = std::max(0, yc - ring); y <= std::min(ny_ - 1, yc + ring); ++y) {
        // A cell wholly beyond the current reach holds nothing that can enter (the reach only
        // shrinks, so the row's is a bound for its cells).
        const double by = origin_.y + cell_ * y;
        const double dy = std::max(std::max(by - self.c.y, self.c.y - (by + cell_)), 0.0);
        const double lim = nearest.cut() + self.r + max_r_ + slack;
        if (dy > lim) continue;
        const double dx_lim_sq = lim * lim - dy * dy;
        const auto cell = [&](int x) {
          const double bx = origin_.x + cell_ * x;
          const double dx = std::max(std::max(bx - self.c.x, self.c.x - (bx + cell_)), 0.0);
          if (dx * dx <= dx_lim_sq) scan(start_[y * nx_ + x], start_[y * nx_ + x + 1]);
        };
        if (y == yc - ring || y == yc + ring) {
          for (int x = x_lo; x <= x_hi; ++x) cell(x);
        } else {
          if (xc - ring >= 0) cell(xc - ring);
          if (xc + ring < nx_) cell(xc + ring);
        }
      }
    }
  }

 private:
  // An agent as the scan reads it, stored in cell order.
  struct Item {
    Circle bound;
    AgentId id;
    int index;
  };

  // Measured on the cross scenario at 100-10,000 agents (docs/performance.md).
  static constexpr double kCellPerSpacing = 1.0;

  int coord(double v, double origin, int n) const {
    const double f = std::floor((v - origin) / cell_);
    if (!(f > 0.0)) return 0;
    if (f >= n - 1) return n - 1;
    return static_cast<int>(f);
  }
  int cellIndex(Vec2 c) const { return coord(c.y, origin_.y, ny_) * nx_ + coord(c.x, origin_.x, nx_); }

  bool ok_ = false;
  const std::vector<Agent>* agents_ = nullptr;
  std::uint64_t step_ = 0;
  double time_ = 0.0;
  std::vector<Circle> bounds_;
  double max_r_ = 0.0, cell_ = 1.0;
  Vec2 origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, fill_, cell_of_;
  std::vector<Item> items_;
};

class OrcaMethod final : public Method {
 public:
  std::string name() const override { return "orca"; }

  void prepare(const Snapshot& snap) override {
    const ParamSet& p = *snap.params;
    params_ = orcaFields().read(&p);
    // Every agent's disk once per step: each agent is ~10 others' neighbour, and a disk costs
    // two cos/sin pairs. decide() uses an entry only while the agent's state is unchanged.
    cache_.clear();
    if (snap.agents != nullptr && snap.types != nullptr) {
      const std::vector<Agent>& agents = *snap.agents;
      for (std::size_t j = 0; j < agents.size(); ++j) {
        const PlacedShape* placed =
            snap.shapes != nullptr && j < snap.shapes->size() ? &(*snap.shapes)[j] : nullptr;
        cache_.push_back({agents[j].state, agents[j].type_index,
                          diskOf(agents[j], snap.typeOf(agents[j]), placed)});
      }
    }
    grid_.build(snap, params_.neighbour_dist);
    // Obstacles may change between steps (editor); rebuilding the chains is cheap.
    vertices_.clear();
    first_vertex_.clear();
    vertex_count_.clear();
    if (snap.obstacles != nullptr) {
      for (const Polygon& poly : *snap.obstacles) {
        const int before = static_cast<int>(vertices_.size());
        const int first = appendObstacle(poly, vertices_);
        first_vertex_.push_back(first);
        vertex_count_.push_back(static_cast<int>(vertices_.size()) - before);
      }
    }
  }

  Decision decide(const Snapshot& snap, std::size_t i, Inspection*) const override {
    const std::vector<Agent>& agents = *snap.agents;
    const Agent& a = agents[i];
    const AgentType& type = snap.typeOf(a);

    const OrcaDisk self = diskFor(snap, i);
    const Vec2 centre = footprintCentreOf(type, a.state);
    OrcaSettings settings;
    settings.time_horizon = params_.time_horizon;
    settings.obstacle_time_horizon = params_.obstacle_time_horizon;
    settings.time_step = snap.control_interval;
    settings.max_speed = type.v_max;

    // RVO2's obstacle range: what the agent can reach within the obstacle horizon.
    const double obstacle_range = params_.obstacle_time_horizon * type.v_max + self.radius;

    thread_local std::vector<Neighbour> found;
    thread_local std::vector<OrcaDisk> disks;
    thread_local std::vector<int> edges;
    thread_local OrcaScratch scratch;
    thread_local NearestAgents nearest;
    if (grid_.validFor(snap))
      grid_.findAgents(i, params_.neighbour_dist, params_.max_neighbours, nearest);
    else
      orcaAgentsUnprepared(snap, i, params_.neighbour_dist, params_.max_neighbours, nearest);
    disks.clear();
    for (std::size_t k = 0; k < nearest.size(); ++k)
      disks.push_back(diskFor(snap, static_cast<std::size_t>(nearest.index(k))));
    found.clear();
    // Without obstacles the search range's offset (a hypot) is not needed.
    if (snap.obstacles != nullptr && !snap.obstacles->empty()) {
      // The obstacle search measures from the snapshot's bounding circle: widen by its offset.
      double search_range = obstacle_range;
      if (snap.shapes != nullptr && i < snap.shapes->size()) {
        const Circle& bound = (*snap.shapes)[i].bound;
        search_range += norm(bound.c - self.position) - bound.r;
      }
      appendObstacles(snap, boundOf(snap, i), std::max(0.0, search_range), found);
    }
    edges.clear();
    for (const Neighbour& n : found)
      if (first_vertex_[n.index] >= 0)
        collectObstacleEdges(self.position, obstacle_range, vertices_, first_vertex_[n.index],
                             vertex_count_[n.index], edges);
    // Edges of all polygons in one nearest-first order (RVO2 sorts obstacle neighbours).
    const Vec2 pos = self.position;
    std::sort(edges.begin(), edges.end(), [&](int ka, int kb) {
      const double da = distSqPointSegment(vertices_[ka].point,
                                           vertices_[vertices_[ka].next].point, pos);
      const double db = distSqPointSegment(vertices_[kb].point,
                                           vertices_[vertices_[kb].next].point, pos);
      return da != db ? da < db : ka < kb;
    });

    const double speed = a.preferred_speed > 0.0 ? std::min(a.preferred_speed, type.v_max)
                                                 : params_.speed_factor * type.v_max;
    // Within the goal tolerance the agent has arrived and stops (one goal distance for both).
    const Vec2 to_goal = a.goal - centre;
    const double goal_distance = norm(to_goal);
    const Vec2 v_pref = goal_distance <= a.goal_tolerance
                            ? Vec2{0.0, 0.0}
                            : preferredVelocityAlong(to_goal, goal_distance, speed,
                                                     params_.slowdown_distance);

    Decision d;
    d.holonomic = true;
    d.command.velocity = orcaVelocity(self, v_pref, settings, disks.data(), disks.size(),
                                      vertices_, edges.data(), edges.size(), scratch);
    d.behaviour = Behaviour::None;
    return d;
  }

 private:
  struct CachedDisk {
    AgentState state;
    int type_index = -1;
    OrcaDisk disk;
  };
  // Agent j's disk: from the prepare() cache when its state is the one cached, else computed.
  OrcaDisk diskFor(const Snapshot& snap, std::size_t j) const {
    const Agent& a = (*snap.agents)[j];
    if (j < cache_.size()) {
      const CachedDisk& c = cache_[j];
      if (c.type_index == a.type_index && c.state.p == a.state.p && c.state.theta == a.state.theta &&
          c.state.v == a.state.v)
        return c.disk;
    }
    return diskOf(a, snap.typeOf(a));
  }

  // The world turns a holonomic agent about its pose origin (the rear axle of a car) to face
  // its velocity; a disk about that origin stays put when it turns. The heading's unit vector
  // comes from the agent's placed shape when that was placed at the same theta (the same bits).
  OrcaDisk diskOf(const Agent& agent, const AgentType& type,
                  const PlacedShape* placed = nullptr) const {
    const bool same_theta = placed != nullptr && std::memcmp(&placed->theta, &agent.state.theta,
                                                             sizeof(double)) == 0;
    const Vec2 velocity =
        agent.state.v * (same_theta ? placed->heading : unitFromAngle(agent.state.theta));
    if (!params_.pivot_disks) return {footprintCentreOf(type, agent.state), velocity, type.bounding_radius};
    double reach = 0.0;
    for (const Circle& c : type.shape.circles) reach = std::max(reach, norm(c.c) + c.r);
    return {agent.state.p, velocity, reach};
  }

  OrcaParams params_;
  std::vector<OrcaObstacleVertex> vertices_;
  std::vector<int> first_vertex_;  ///< per polygon, -1 if it has fewer than 2 vertices
  std::vector<int> vertex_count_;
  std::vector<CachedDisk> cache_;  ///< per agent of the prepared snapshot
  NeighbourGrid grid_;              ///< neighbour search of the prepared snapshot
};

}  // namespace

std::unique_ptr<Method> makeOrca() { return std::make_unique<OrcaMethod>(); }

}  // namespace arvo
