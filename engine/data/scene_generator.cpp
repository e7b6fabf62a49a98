// The scene generator's request checks, placement, validation and output. The layouts of the
// families are in engine/data/scene_generator_families.cpp. docs/generator.md describes the rules.
#include "engine/data/scene_generator.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "engine/core/kinematics.hpp"
#include "engine/data/scene_generator_build.hpp"

namespace arvo {

namespace gen {
namespace {

constexpr const char* kWhere = "generate";  // InputError::file for request errors

std::string number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

/// v rounded to 1/scale (scale a power of ten): the nearest double to the short decimal.
double roundTo(double v, double scale) { return std::round(v * scale) / scale; }
Vec2 roundPoint(Vec2 p) { return {roundTo(p.x, 1e3), roundTo(p.y, 1e3)}; }

/// Free road a type demands ahead at the start beyond its braking distance (m): a vehicle whose
/// nose starts against another body cannot get away without reversing.
double defaultLookahead(const AgentType& t) {
  if (t.motion == MotionModel::Pedestrian) return 0.5;
  return std::clamp(0.5 * t.length(), 1.0, 2.5);
}

constexpr double kGoalRoom = 8.0;  // m of scene beyond every goal (along padded axes)

double goalToleranceFor(const AgentType& t) {
  if (t.motion == MotionModel::Pedestrian) return 0.5;
  return std::clamp(0.33 * t.length(), 1.0, 1.5);
}

struct SpeedLaw {
  double mean, sd, lo, hi;  // m/s
};
/// Free speeds in dense mixed urban traffic: walkers about 1.3 m/s (Weidmann), cyclists and
/// tricycles 4 m/s, cars 6 m/s (about 20 km/h in a shared space).
SpeedLaw speedLaw(const AgentType& t) {
  if (t.name == "pedestrian") return {1.30, 0.20, 0.8, 1.8};
  if (t.name == "bicycle") return {4.0, 0.7, 2.5, 5.5};
  if (t.name == "tricycle") return {4.2, 0.8, 2.5, 6.5};
  if (t.name == "car") return {6.0, 1.2, 3.5, 9.0};
  return {0.5 * t.v_max, 0.1 * t.v_max, 0.3 * t.v_max, 0.8 * t.v_max};
}

double signedArea(const Polygon& p) {
  double s = 0.0;
  const std::size_t n = p.vertices.size();
  for (std::size_t i = 0; i < n; ++i) s += cross(p.vertices[i], p.vertices[(i + 1) % n]);
  return 0.5 * s;
}

/// A capsule of radius r from a to b as a prepared shape.
PreparedShape capsule(Vec2 a, Vec2 b, double r) {
  PreparedShape s;
  s.t.push_back(prepareTuple({a, r}, {b, r}));
  s.bound = {(a + b) * 0.5, 0.5 * norm(b - a) + r};
  return s;
}

bool near(const PreparedShape& a, const PreparedShape& b, double gap) {
  return norm(a.bound.c - b.bound.c) <= a.bound.r + b.bound.r + gap;
}

[[noreturn]] void fail(const std::string& option, const std::string& message) {
  InputError e;
  e.file = kWhere;
  e.pointer = option;
  e.message = message;
  throw InputErrors({e});
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

const FamilyEntry* findEntry(const std::string& name) {
  for (const FamilyEntry& e : familyTable())
    if (e.family.name == name) return &e;
  return nullptr;
}

/// Every problem of the request at once; the resolved mix and knobs on success.
void checkRequest(const GeneratorRequest& req, const FamilyEntry*& entry,
                  std::vector<std::pair<std::string, double>>& mix,
                  std::vector<std::pair<std::string, double>>& knobs) {
  std::vector<InputError> errors;
  auto error = [&](const std::string& option, const std::string& message) {
    InputError e;
    e.file = kWhere;
    e.pointer = option;
    e.message = message;
    errors.push_back(e);
  };
  entry = findEntry(req.family);
  if (!entry) {
    std::vector<std::string> names;
    for (const FamilyEntry& e : familyTable()) names.push_back(e.family.name);
    fail("FAMILY", "unknown family '" + req.family + "' (expected one of: " + joinNames(names) +
                       "; list them with: autorvo generate --list)");
  }
  const GeneratorFamily& fam = entry->family;
  if (req.agents < 0 || req.agents > kGeneratorMaxAgents)
    error("--agents", "expected 1 to " + std::to_string(kGeneratorMaxAgents) +
                          " agents (0: from --density or the family default), got " +
                          std::to_string(req.agents));
  if (!std::isfinite(req.density) || req.density < 0.0 || req.density > kGeneratorMaxDensity)
    error("--density", "expected agents per 100 m^2 of the conflict zone in (0, " +
                           number(kGeneratorMaxDensity) + "] (0: unused), got " +
                           number(req.density));
  else if (req.density > 0.0 && req.agents > 0)
    error("--density", "give either --agents or --density, not both");
  if (req.method.empty()) error("--method", "expected a method name");

  // Mix: built-in type names, shares >= 0, at least one > 0.
  const std::vector<AgentType> builtin = builtinTypes();
  std::vector<std::string> type_names;
  for (const AgentType& t : builtin) type_names.push_back(t.name);
  const auto& source = req.mix.empty() ? fam.default_mix : req.mix;
  double total = 0.0;
  bool mix_ok = true;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const auto& [name, share] = source[i];
    const std::string opt = "--mix " + name;
    if (std::find(type_names.begin(), type_names.end(), name) == type_names.end()) {
      error(opt, "unknown type '" + name + "' (expected one of: " + joinNames(type_names) + ")");
      mix_ok = false;
      continue;
    }
    for (std::size_t j = 0; j < i; ++j)
      if (source[j].first == name) {
        error(opt, "type given twice");
        mix_ok = false;
      }
    if (!std::isfinite(share) || share < 0.0) {
      error(opt, "expected a share >= 0, got " + number(share));
      mix_ok = false;
      continue;
    }
    total += share;
  }
  if (mix_ok && !(total > 0.0)) error("--mix", "expected at least one share > 0");
  if (mix_ok && total > 0.0)
    for (const auto& [name, share] : source)
      if (share > 0.0) mix.emplace_back(name, share / total);

  // Knobs: the family's, in range, integers where integer; defaults for the rest.
  std::vector<std::string> knob_names;
  for (const GeneratorKnob& k : fam.knobs) knob_names.push_back(k.name);
  for (std::size_t i = 0; i < req.knobs.size(); ++i) {
    const auto& [name, value] = req.knobs[i];
    const std::string opt = "--knob " + name;
    const auto it = std::find_if(fam.knobs.begin(), fam.knobs.end(),
                                 [&](const GeneratorKnob& k) { return k.name == name; });
    if (it == fam.knobs.end()) {
      error(opt, "unknown knob '" + name + "' for family " + fam.name + " (expected one of: " +
                     joinNames(knob_names) + ")");
      continue;
    }
    for (std::size_t j = 0; j < i; ++j)
      if (req.knobs[j].first == name) error(opt, "knob given twice");
    if (!std::isfinite(value) || value < it->lo || value > it->hi) {
      error(opt, "expected " + std::string(it->integer ? "an integer" : "a number") + " in [" +
                     number(it->lo) + ", " + number(it->hi) + "] " + it->unit + ", got " +
                     number(value));
      continue;
    }
    if (it->integer && value != std::floor(value))
      error(opt, "expected an integer, got " + number(value));
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  for (const GeneratorKnob& k : fam.knobs) {
    double v = k.def;
    for (const auto& [name, value] : req.knobs)
      if (name == k.name) v = value;
    knobs.emplace_back(k.name, v);
  }
}

}  // namespace

double Rng::normal() {
  const double u1 = 1.0 - unit();  // (0, 1]: log stays finite
  const double u2 = unit();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

Polygon rectangle(Vec2 centre, double length, double width, double angle) {
  Polygon p;
  const Vec2 u = unitFromAngle(angle), v = perp(u);
  for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
    p.vertices.push_back(roundPoint(centre + u * (0.5 * length * a) + v * (0.5 * width * b)));
  return p;
}

Polygon regularPolygon(Vec2 centre, double radius, int sides, double phase) {
  Polygon p;
  for (int i = 0; i < sides; ++i)
    p.vertices.push_back(roundPoint(centre + unitFromAngle(phase + kTwoPi * i / sides) * radius));
  return p;
}

double polygonArea(const Polygon& p) { return std::abs(signedArea(p)); }

Polygon clipToBox(const Polygon& p, Vec2 lo, Vec2 hi) {
  std::vector<Vec2> out = p.vertices;
  // One half-plane at a time: keep points with side(q) >= 0.
  auto clip = [&](auto side, auto cut) {
    std::vector<Vec2> in;
    in.swap(out);
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Vec2 a = in[i], b = in[(i + 1) % in.size()];
      const bool ka = side(a) >= 0.0, kb = side(b) >= 0.0;
      if (ka) out.push_back(a);
      if (ka != kb) out.push_back(roundPoint(cut(a, b)));
    }
  };
  auto atX = [](double x) {
    return [x](Vec2 a, Vec2 b) { return Vec2{x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)}; };
  };
  auto atY = [](double y) {
    return [y](Vec2 a, Vec2 b) { return Vec2{a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y), y}; };
  };
  clip([&](Vec2 q) { return q.x - lo.x; }, atX(lo.x));
  clip([&](Vec2 q) { return hi.x - q.x; }, atX(hi.x));
  clip([&](Vec2 q) { return q.y - lo.y; }, atY(lo.y));
  clip([&](Vec2 q) { return hi.y - q.y; }, atY(hi.y));
  // Drop repeated points (a vertex on the box edge is kept and also cut).
  Polygon r;
  for (const Vec2 q : out)
    if (r.vertices.empty() || q != r.vertices.back()) r.vertices.push_back(q);
  while (r.vertices.size() > 1 && r.vertices.front() == r.vertices.back()) r.vertices.pop_back();
  return r;
}

// ---------------------------------------------------------------------------------------------
// Build

Build::Build(const GeneratorRequest& req, const GeneratorFamily& fam,
             std::vector<std::pair<std::string, double>> mix,
             std::vector<std::pair<std::string, double>> knobs)
    : rng(0), family(fam), req_(req), mix_(std::move(mix)), knobs_(std::move(knobs)) {
  // One stream per family and seed: the same seed gives unrelated layouts in two families.
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : fam.name) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  rng = Rng(h ^ (req.seed * 0x9e3779b97f4a7c15ull));
  registerEngineParams();
  scene.types = builtinTypes();
  for (const AgentType& t : scene.types) type_shapes_.push_back(prepareShape(t.shape));
  scene.params = ParamSet::defaults();
  scene.seed = req.seed;
  scene.method = req.method;
  scene.dt = 1.0 / 30.0;
  scene.control_interval = 0.1;
}

double Build::knob(const std::string& name) const {
  for (const auto& [n, v] : knobs_)
    if (n == name) return v;
  throw std::logic_error("scene generator: family " + family.name + " has no knob " + name);
}

void Build::setZone(std::vector<Polygon> pieces, const std::vector<Polygon>& holes) {
  zone_ = std::move(pieces);
  zone_area_ = 0.0;
  for (const Polygon& p : zone_) zone_area_ += polygonArea(p);
  for (const Polygon& p : holes) zone_area_ -= polygonArea(p);
}

int Build::agentCount() const {
  if (req_.agents > 0) return req_.agents;
  if (req_.density > 0.0) {
    const double exact = req_.density * zone_area_ / 100.0;
    const int n = static_cast<int>(std::lround(exact));
    if (n < 1)
      fail("--density", number(req_.density) + " per 100 m^2 of this scene's conflict zone (" +
                            number(std::round(zone_area_)) + " m^2) is less than one agent");
    if (n > kGeneratorMaxAgents)
      fail("--density", number(req_.density) + " per 100 m^2 of this scene's conflict zone (" +
                            number(std::round(zone_area_)) + " m^2) is " + std::to_string(n) +
                            " agents, more than the " + std::to_string(kGeneratorMaxAgents) +
                            " the generator places");
    return n;
  }
  return family.default_agents;
}

int Build::typeIndex(const std::string& name) const {
  for (std::size_t i = 0; i < scene.types.size(); ++i)
    if (scene.types[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Build::isWalker(int t) const { return type(t).motion == MotionModel::Pedestrian; }

double Build::share(const std::string& name) const {
  for (const auto& [n, s] : mix_)
    if (n == name) return s;
  return 0.0;
}

std::vector<int> Build::agentTypes(int n) const {
  // Largest remainder: the counts match the shares as closely as whole agents can.
  std::vector<int> count(mix_.size());
  std::vector<std::pair<double, std::size_t>> rest;
  int given = 0;
  for (std::size_t i = 0; i < mix_.size(); ++i) {
    const double q = n * mix_[i].second;
    count[i] = static_cast<int>(std::floor(q));
    given += count[i];
    rest.emplace_back(q - count[i], i);
  }
  std::stable_sort(rest.begin(), rest.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; given < n; ++k, ++given) ++count[rest[k % rest.size()].second];
  std::vector<std::size_t> order(mix_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  // Larger bodies first: they are the hardest to fit.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const AgentType& ta = type(typeIndex(mix_[a].first));
    const AgentType& tb = type(typeIndex(mix_[b].first));
    return ta.length() * ta.width > tb.length() * tb.width;
  });
  std::vector<int> out;
  for (const std::size_t i : order)
    for (int k = 0; k < count[i]; ++k) out.push_back(typeIndex(mix_[i].first));
  return out;
}

void Build::addObstacle(Polygon poly) {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi = -lo;
  for (const Vec2 v : poly.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  obstacle_c_.push_back((lo + hi) * 0.5);
  obstacle_r_.push_back(0.5 * norm(hi - lo));
  obstacle_edges_.push_back(preparePolygonEdges(poly));
  obstacle_edges_.back().bound = {obstacle_c_.back(), obstacle_r_.back()};
  scene.obstacles.push_back(std::move(poly));
}

bool Build::clearOfObstacles(Vec2 p, double r, double margin) const {
  for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
    if (norm(p - obstacle_c_[k]) > obstacle_r_[k] + r + margin) continue;
    if (polygonSignedDistance(scene.obstacles[k], p) < r + margin) return false;
  }
  return true;
}

double Build::preferredSpeed(int t) {
  const AgentType& ty = type(t);
  const SpeedLaw law = speedLaw(ty);
  const double scale = isWalker(t) ? 1.0 : vehicle_speed_scale;
  const double v = std::clamp(law.mean + law.sd * rng.normal(), law.lo, law.hi) * scale;
  return roundTo(std::min(v, ty.v_max), 100.0);
}

bool Build::fits(const PreparedShape& body, const PreparedShape& road, Vec2 dir,
                 bool moving) const {
  for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
    const PreparedShape& edges = obstacle_edges_[k];
    const Polygon& poly = scene.obstacles[k];
    if (near(body, edges, kGeneratorObstacleMargin) &&
        preparedPolygonSeparation(body, edges, poly, kGeneratorObstacleMargin) <
            kGeneratorObstacleMargin)
      return false;
    // A moving agent must not start with an obstacle within its braking distance.
    if (moving && near(road, edges, 0.0) && preparedPolygonSeparation(road, edges, poly, 0.0) <= 0.0)
      return false;
  }
  for (const Placed& o : placed_) {
    if (near(body, o.body, kGeneratorBodyMargin) &&
        preparedShapeSeparation(body, o.body, kGeneratorBodyMargin) < kGeneratorBodyMargin)
      return false;
    if (near(road, o.body, 0.0) && preparedShapeSeparation(road, o.body, 0.0) <= 0.0) return false;
    if (near(body, o.road, 0.0) && preparedShapeSeparation(body, o.road, 0.0) <= 0.0) return false;
    // Head-on: neither may start inside the other's braking distance.
    if (dot(dir, o.dir) < -0.5 && near(road, o.road, 0.0) &&
        preparedShapeSeparation(road, o.road, 0.0) <= 0.0)
      return false;
  }
  return true;
}

bool Build::brakingApart(int t, const Pose& pose, double speed, const Placed& o) const {
  if (!(speed > 0.0) && !(o.speed > 0.0)) return true;  // both at rest: the body check decides
  const AgentType& ta = type(t);
  const AgentType& tb = type(o.type_index);
  const double stop_a = speed / ta.b_max, stop_b = o.speed / tb.b_max;
  const double dt = 1.0 / 30.0;
  const int steps = static_cast<int>(std::ceil(std::max(stop_a, stop_b) / dt)) + 1;
  auto along = [](double v, double b, double stop, double time) {
    const double tt = std::min(time, stop);
    return v * tt - 0.5 * b * tt * tt;
  };
  PreparedShape a, b;
  for (int k = 1; k <= steps; ++k) {
    const double time = k * dt;
    const Pose pa{pose.p + unitFromAngle(pose.theta) * along(speed, ta.b_max, stop_a, time),
                  pose.theta};
    const Pose pb{o.pose.p + unitFromAngle(o.pose.theta) * along(o.speed, tb.b_max, stop_b, time),
                  o.pose.theta};
    placePrepared(type_shapes_[static_cast<std::size_t>(t)], pa, a);
    placePrepared(type_shapes_[static_cast<std::size_t>(o.type_index)], pb, b);
    if (preparedShapeSeparation(a, b, kGeneratorBodyMargin) < kGeneratorBodyMargin) return false;
  }
  return true;
}

bool Build::canTurnOnto(int t, Vec2 centre, double heading, const std::vector<Vec2>& path) const {
  const AgentType& ty = type(t);
  const double radius = turningRadius(ty.phi_max, ty.wheelbase);
  // The route's point 2 R + 2 m on (or its end) must lie ahead on a forward arc no tighter than
  // the turning circle: (x^2 + y^2) / 2|y| >= R in the rear-axle frame.
  const Vec2 target = pointAlong(path, 2.0 * radius + 2.0);
  const Vec2 rear = centre - rotate(ty.footprintCentre(), heading);
  const Vec2 rel = rotate(target - rear, -heading);
  if (rel.x <= 0.0) return false;
  return std::abs(rel.y) < 1e-9 || normSq(rel) / (2.0 * std::abs(rel.y)) >= radius;
}

bool Build::canDriveOut(int t, Vec2 centre, double heading) const {
  // A parked vehicle gets out by driving straight on a little, then a quarter turn at full lock
  // either way, clear of every obstacle (other agents move too and are not counted).
  const AgentType& ty = type(t);
  const double radius = turningRadius(ty.phi_max, ty.wheelbase);
  const Vec2 rear0 = centre - rotate(ty.footprintCentre(), heading);
  const Vec2 dir = unitFromAngle(heading);
  PreparedShape body;
  auto clear = [&](Vec2 rear, double theta) {
    placePrepared(type_shapes_[static_cast<std::size_t>(t)], {rear, theta}, body);
    for (std::size_t k = 0; k < scene.obstacles.size(); ++k)
      if (near(body, obstacle_edges_[k], 0.05) &&
          preparedPolygonSeparation(body, obstacle_edges_[k], scene.obstacles[k], 0.05) < 0.05)
        return false;
    return true;
  };
  for (double straight = 0.0; straight <= 4.0 + 1e-9; straight += 0.5) {
    bool line = true;
    for (double s = 0.25; s <= straight + 1e-9 && line; s += 0.25) line = clear(rear0 + dir * s, heading);
    if (!line) break;  // longer straights hit the same obstacle
    for (const double side : {1.0, -1.0}) {
      bool ok = true;
      for (int step = 1; step <= 30 && ok; ++step) {
        const double a = 0.5 * kPi * step / 30.0;
        const Vec2 rear = rear0 + dir * straight +
                          (dir * std::sin(a) + perp(dir) * (side * (1.0 - std::cos(a)))) * radius;
        ok = clear(rear, heading + side * a);
      }
      if (ok) return true;
    }
  }
  return false;
}

bool Build::routeMeetsZone(const std::vector<Vec2>& path) const {
  for (const Polygon& piece : zone_) {
    if (pointInPolygon(piece, path.front())) return true;
    const std::size_t n = piece.vertices.size();
    for (std::size_t k = 1; k < path.size(); ++k)
      for (std::size_t i = 0; i < n; ++i)
        if (segmentsIntersect(path[k - 1], path[k], piece.vertices[i], piece.vertices[(i + 1) % n]))
          return true;
  }
  return false;
}

const Roadmap& Build::roadmapFor(int t) {
  if (roadmap_obstacles_ != scene.obstacles.size() || roadmap_type_.size() != scene.types.size()) {
    // Obstacles are only ever added (or replaced at once in finish), so their count tells.
    roadmaps_.clear();
    roadmap_type_.assign(scene.types.size(), -1);
    roadmap_obstacles_ = scene.obstacles.size();
  }
  int& slot = roadmap_type_[static_cast<std::size_t>(t)];
  if (slot < 0) {
    slot = static_cast<int>(roadmaps_.size());
    roadmaps_.emplace_back(scene.obstacles, 0.5 * type(t).width + kGeneratorRouteMargin);
  }
  return roadmaps_[static_cast<std::size_t>(slot)];
}

bool Build::placeOne(int t, int fi, int tries) {
  const Flow& flow = flows_[static_cast<std::size_t>(fi)];
  const std::size_t f = static_cast<std::size_t>(fi);
  const AgentType& ty = type(t);
  const double half_width = 0.5 * ty.width;
  const double pref = preferredSpeed(t);
  const double v0 = flow.at_rest ? 0.0 : roundTo(knob("start_speed") * pref, 100.0);
  const double braking = v0 * 0.5 + v0 * v0 / (2.0 * ty.b_max);  // 0.5 s reaction, then b_max
  const double ahead = (flow.lookahead >= 0.0 ? flow.lookahead : defaultLookahead(ty)) + braking;
  const Region& s = flow.start;
  auto lateral = [&](const Region& r) {
    const double lo = r.l_lo + half_width, hi = r.l_hi - half_width;
    return lo <= hi ? rng.uniform(lo, hi) : 0.5 * (r.l_lo + r.l_hi);
  };
  for (int attempt = 0; attempt < tries; ++attempt) {
    // A growing region fills from the front: after a few misses, look in its last 15 m.
    const double d_hi = flow.grow ? std::max(s.d_hi, entryDepth(flow.entry)) : s.d_hi;
    const double d_from = flow.grow && attempt >= 10 ? std::max(s.d_lo, d_hi - 15.0) : s.d_lo;
    const double d = rng.uniform(d_from, std::max(d_from, d_hi));
    const Vec2 centre = roundPoint(s.at(d, lateral(s)));
    const Region& g = flow.goal;
    const double gd = rng.uniform(g.d_lo, g.d_hi);
    double gl = lateral(g);
    if (flow.goal_spread >= 0.0) {
      const double lo = g.l_lo + half_width, hi = std::max(lo, g.l_hi - half_width);
      gl = std::clamp(dot(centre - g.o, perp(g.u)) + rng.uniform(-flow.goal_spread, flow.goal_spread),
                      lo, hi);
    }
    const Vec2 goal = roundPoint(g.at(gd, gl));
    const double jitter = rng.uniform(-flow.jitter_deg, flow.jitter_deg);
    if (!clearOfObstacles(goal, half_width, kGeneratorObstacleMargin)) continue;
    // Open ground: the heading follows the route, so the route comes first.
    std::vector<Vec2> path;
    auto routeOk = [&] {
      if (flow.route != Flow::Route::Search) {
        path = {centre, goal};
        return flow.route == Flow::Route::None || routeMeetsZone(path);
      }
      path = scene.obstacles.empty() ? std::vector<Vec2>{centre, goal}
                                     : roadmapFor(t).route(centre, goal);
      return !path.empty() && routeMeetsZone(path);
    };
    auto poseFits = [&](double heading) {
      const Vec2 dir = unitFromAngle(heading);
      PreparedShape body;
      placePrepared(type_shapes_[static_cast<std::size_t>(t)],
                    {centre - rotate(ty.footprintCentre(), heading), heading}, body);
      const Vec2 nose = centre + dir * (0.5 * ty.length());
      PreparedShape road = capsule(nose, nose + dir * ahead, half_width);
      if (!fits(body, road, dir, v0 > 0.0)) return false;
      // Crossing roads: braking together from the start must not meet (a start inside an
      // inevitable collision no method can avoid; docs/autorvo-method.md "The safety guarantee").
      const Pose pose{centre - rotate(ty.footprintCentre(), heading), heading};
      for (const Placed& o : placed_)
        if (near(road, o.road, 0.0) && !brakingApart(t, pose, v0, o)) return false;
      pending_ = {std::move(body), std::move(road), dir, flow.entry, {}, 0, t, pose, v0};
      return true;
    };
    double heading = 0.0;
    if (flow.face_goal) {
      // The route is dear: first the pose facing the goal straight (most crowded candidates fail
      // there), then the route and the pose along its first leg.
      if (!poseFits(degToRad(roundTo(radToDeg(angleOf(goal - centre)) + jitter, 100.0))) ||
          !routeOk())
        continue;
      heading = degToRad(roundTo(radToDeg(angleOf(path[1] - path[0])) + jitter, 100.0));
      if (!poseFits(heading)) continue;
    } else {
      heading = degToRad(roundTo(radToDeg(angleOf(-s.u)) + jitter, 100.0));
      if (!poseFits(heading) || !routeOk()) continue;
    }
    if (ty.motion == MotionModel::Car &&
        !(flow.at_rest ? canDriveOut(t, centre, heading) : canTurnOnto(t, centre, heading, path)))
      continue;
    AgentDef a;
    a.id = static_cast<AgentId>(scene.agents.size());
    a.type = ty.name;
    a.position = centre;
    a.heading = heading;
    a.speed = v0;
    a.goal = goal;
    a.goal_tolerance = goalToleranceFor(ty);
    a.preferred_speed = pref;
    scene.agents.push_back(a);
    if (flow.route == Flow::Route::Search) {
      pending_.path = std::move(path);
      pending_.path_obstacles = scene.obstacles.size();
    }
    placed_.push_back(std::move(pending_));
    if (flow.entry >= static_cast<int>(per_entry_.size())) per_entry_.resize(static_cast<std::size_t>(flow.entry) + 1, 0);
    ++per_entry_[static_cast<std::size_t>(flow.entry)];
    depth_used_[f] = std::max(depth_used_[f], d + 0.5 * ty.length());
    goal_depth_used_[f] = std::max(goal_depth_used_[f], gd);
    return true;
  }
  return false;
}

double& Build::entryDepthRef(int entry) {
  const std::size_t e = static_cast<std::size_t>(entry);
  if (entry_depth_.size() <= e) entry_depth_.resize(e + 1, 0.0);
  return entry_depth_[e];
}

double Build::entryDepth(int entry) const {
  const std::size_t e = static_cast<std::size_t>(entry);
  return e < entry_depth_.size() ? entry_depth_[e] : 0.0;
}

int Build::addFlow(Flow flow) {
  flows_.push_back(std::move(flow));
  depth_used_.push_back(flows_.back().start.d_lo);
  goal_depth_used_.push_back(flows_.back().goal.d_lo);
  return static_cast<int>(flows_.size()) - 1;
}

void Build::place(const std::vector<int>& types) {
  std::vector<int> flow_of(types.size());
  std::vector<double> need(flows_.size(), 0.0);
  for (std::size_t i = 0; i < types.size(); ++i) {
    const bool walker = isWalker(types[i]);
    double total = 0.0;
    for (const Flow& f : flows_) total += walker ? f.weight.walker : f.weight.vehicle;
    if (!(total > 0.0))
      throw std::logic_error("scene generator: family " + family.name + " has no flow for " +
                             type(types[i]).name);
    double pick = rng.uniform(0.0, total);
    std::size_t k = 0;
    for (; k + 1 < flows_.size(); ++k) {
      pick -= walker ? flows_[k].weight.walker : flows_[k].weight.vehicle;
      if (pick < 0.0) break;
    }
    while ((walker ? flows_[k].weight.walker : flows_[k].weight.vehicle) <= 0.0) --k;  // rounding
    flow_of[i] = static_cast<int>(k);
    const AgentType& t = type(types[i]);
    // Random sequential packing fills about half the plane: twice the footprint with its gaps.
    need[k] += 2.0 * (t.length() + defaultLookahead(t)) * (t.width + 2.0 * kGeneratorBodyMargin);
  }
  // Flows of one entry share its start region: they deepen it together.
  std::vector<double> entry_need;
  for (std::size_t k = 0; k < flows_.size(); ++k) {
    if (!flows_[k].grow) continue;
    const Region& s = flows_[k].start;
    const std::size_t e = static_cast<std::size_t>(flows_[k].entry);
    if (entry_need.size() <= e) entry_need.resize(e + 1, 0.0);
    entry_need[e] += need[k] / std::max(1.0, s.l_hi - s.l_lo);
  }
  for (std::size_t k = 0; k < flows_.size(); ++k) {
    if (!flows_[k].grow) continue;
    const Region& s = flows_[k].start;
    double& depth = entryDepthRef(flows_[k].entry);
    depth = std::max(depth, s.d_lo + entry_need[static_cast<std::size_t>(flows_[k].entry)]);
  }
  const std::string option = req_.density > 0.0 ? "--density" : "--agents";
  for (std::size_t i = 0; i < types.size(); ++i) {
    int f = flow_of[i];
    // A full fixed region (a sidewalk, a crossing) passes its agent on to a growing flow of
    // the same class, the first by weight.
    if (!flows_[static_cast<std::size_t>(f)].grow && !placeOne(types[i], f, 40)) {
      const bool walker = isWalker(types[i]);
      int best = -1;
      for (std::size_t k = 0; k < flows_.size(); ++k) {
        const double w = walker ? flows_[k].weight.walker : flows_[k].weight.vehicle;
        const double wb = best < 0 ? 0.0
                                   : walker ? flows_[static_cast<std::size_t>(best)].weight.walker
                                            : flows_[static_cast<std::size_t>(best)].weight.vehicle;
        if (flows_[k].grow && w > wb) best = static_cast<int>(k);
      }
      if (best < 0)
        fail(option, std::to_string(types.size()) + " agents do not fit in this " + family.name +
                         " (no room left for a " + type(types[i]).name + " in flow " +
                         flows_[static_cast<std::size_t>(f)].name + "); ask for fewer");
      f = best;
    } else if (!flows_[static_cast<std::size_t>(f)].grow) {
      continue;  // placed
    }
    const Region& s = flows_[static_cast<std::size_t>(f)].start;
    double& depth = entryDepthRef(flows_[static_cast<std::size_t>(f)].entry);
    // No room: deepen the region by about half the agent's own length with its free road.
    const AgentType& ty = type(types[i]);
    const double step = std::max(2.0, 0.5 * (ty.length() + defaultLookahead(ty)) + 1.0);
    while (!placeOne(types[i], f, 30)) {
      if (depth - s.d_lo > 600.0)
        fail(option, std::to_string(types.size()) + " agents do not fit in this " + family.name +
                         " (no room left for a " + ty.name + " in flow " +
                         flows_[static_cast<std::size_t>(f)].name + "); ask for fewer");
      depth += step;
    }
  }
}

void Build::setBounds(const std::vector<Vec2>& extra, Vec2 pad) {
  const double inf = std::numeric_limits<double>::infinity();
  Vec2 lo{inf, inf}, hi{-inf, -inf};
  auto take = [&](Vec2 p, Vec2 grow) {
    lo = {std::min(lo.x, p.x - grow.x), std::min(lo.y, p.y - grow.y)};
    hi = {std::max(hi.x, p.x + grow.x), std::max(hi.y, p.y + grow.y)};
  };
  // Room past every goal: an agent that cannot quite reach its goal in a crowd must not be
  // pressed against the edge of the scene.
  const Vec2 goal_pad{std::max(pad.x, kGoalRoom), std::max(pad.y, kGoalRoom)};
  for (const AgentDef& a : scene.agents) {
    take(a.position, pad);
    take(a.goal, {pad.x > 0.0 ? goal_pad.x : 0.0, pad.y > 0.0 ? goal_pad.y : 0.0});
  }
  for (const Vec2 p : extra) take(p, {0.0, 0.0});
  scene.bounds_min = {std::floor(lo.x), std::floor(lo.y)};
  scene.bounds_max = {std::ceil(hi.x), std::ceil(hi.y)};
}

void Build::finish() {
  auto bug = [&](const std::string& what) {
    throw std::logic_error("scene generator bug: " + family.name + " seed " +
                           std::to_string(req_.seed) + ": " + what);
  };
  auto inside = [&](Vec2 p) {
    return p.x >= scene.bounds_min.x - 1e-9 && p.x <= scene.bounds_max.x + 1e-9 &&
           p.y >= scene.bounds_min.y - 1e-9 && p.y <= scene.bounds_max.y + 1e-9;
  };
  // Every body clear of every obstacle (walls may have come after the agents) and every route
  // open, inside the bounds and through the zone. The obstacles are trimmed to the bounds only
  // afterwards: trimming removes obstacle outside them, so margins and routes still hold.
  double slowest = 0.0;
  for (std::size_t i = 0; i < scene.agents.size(); ++i) {
    const AgentDef& a = scene.agents[i];
    const int t = typeIndex(a.type);
    for (std::size_t k = 0; k < scene.obstacles.size(); ++k)
      if (preparedPolygonSeparation(placed_[i].body, obstacle_edges_[k], scene.obstacles[k],
                                    kGeneratorObstacleMargin) < kGeneratorObstacleMargin - 1e-9)
        bug("agent " + std::to_string(a.id) + " is too close to an obstacle");
    std::vector<Vec2> path = placed_[i].path;
    if (path.empty() || placed_[i].path_obstacles != scene.obstacles.size())
      path = scene.obstacles.empty() ? std::vector<Vec2>{a.position, a.goal}
                                     : roadmapFor(t).route(a.position, a.goal);
    if (path.empty()) bug("agent " + std::to_string(a.id) + " cannot reach its goal");
    if (!routeMeetsZone(path)) bug("agent " + std::to_string(a.id) + " never enters the conflict zone");
    double length = 0.0;
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (!inside(path[k])) bug("agent " + std::to_string(a.id) + "'s route leaves the bounds");
      if (k > 0) length += norm(path[k] - path[k - 1]);
    }
    slowest = std::max(slowest, length / a.preferred_speed);
  }
  // Walls and blocks may be built long: trim them to the bounds grown by 0.5 m, and close the
  // bounds with a 1 m frame outside them, so no route runs round a trimmed end outside the scene.
  if (!scene.obstacles.empty()) {
    const Vec2 lo = scene.bounds_min, hi = scene.bounds_max, grow{0.5, 0.5};
    std::vector<Polygon> clipped;
    for (const Polygon& poly : scene.obstacles) {
      Polygon c = clipToBox(poly, lo - grow, hi + grow);
      if (c.vertices.size() >= 3 && polygonArea(c) > 1e-6) clipped.push_back(std::move(c));
    }
    auto box = [](double x0, double y0, double x1, double y1) {
      return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
    };
    clipped.push_back(box(lo.x - 1.0, lo.y - 1.0, hi.x + 1.0, lo.y));
    clipped.push_back(box(lo.x - 1.0, hi.y, hi.x + 1.0, hi.y + 1.0));
    clipped.push_back(box(lo.x - 1.0, lo.y, lo.x, hi.y));
    clipped.push_back(box(hi.x, lo.y, hi.x + 1.0, hi.y));
    scene.obstacles = std::move(clipped);
  }
  // Duration: 1.5 x the slowest free-flow trip, plus 1 s per agent of the busiest entry (a
  // queue discharging about one agent a second), plus 10 s; whole tens of seconds, >= 30 s.
  int busiest = 0;
  for (const int n : per_entry_) busiest = std::max(busiest, n);
  scene.duration = std::max(30.0, 10.0 * std::ceil((1.5 * slowest + busiest + 10.0) / 10.0));

  scene.name = family.name + "-s" + std::to_string(req_.seed);
  std::string counts;
  for (const AgentType& t : scene.types) {
    int n = 0;
    for (const AgentDef& a : scene.agents) n += a.type == t.name;
    if (n > 0) counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + t.name;
  }
  const double density = 100.0 * static_cast<double>(scene.agents.size()) / zone_area_;
  char facts[160];
  std::snprintf(facts, sizeof facts, "conflict zone %.0f m^2, %.2f agents per 100 m^2", zone_area_,
                density);
  scene.description = "Generated " + family.name + " scene: " +
                      std::to_string(scene.agents.size()) + " agents (" + counts + "), " + facts +
                      ". Reproduce: " + generatorCommand(req_) + " --out " + scene.name + ".json";
  if (auto err = scene.params.set("world.remove_at_goal", 1.0)) bug(*err);
}

}  // namespace gen

const std::vector<GeneratorFamily>& generatorFamilies() {
  static const std::vector<GeneratorFamily> families = [] {
    std::vector<GeneratorFamily> out;
    for (const gen::FamilyEntry& e : gen::familyTable()) out.push_back(e.family);
    return out;
  }();
  return families;
}

const GeneratorFamily* findGeneratorFamily(const std::string& name) {
  for (const GeneratorFamily& f : generatorFamilies())
    if (f.name == name) return &f;
  return nullptr;
}

std::string generatorCommand(const GeneratorRequest& req) {
  std::string cmd = "autorvo generate " + req.family + " --seed " + std::to_string(req.seed);
  if (req.agents > 0) cmd += " --agents " + std::to_string(req.agents);
  if (req.density > 0.0) cmd += " --density " + gen::number(req.density);
  if (!req.mix.empty()) {
    cmd += " --mix ";
    for (std::size_t i = 0; i < req.mix.size(); ++i)
      cmd += (i ? "," : "") + req.mix[i].first + "=" + gen::number(req.mix[i].second);
  }
  // Knobs in the family's order: the order given does not change the scene.
  const GeneratorFamily* fam = findGeneratorFamily(req.family);
  if (fam)
    for (const GeneratorKnob& k : fam->knobs)
      for (const auto& [name, value] : req.knobs)
        if (name == k.name) cmd += " --knob " + name + "=" + gen::number(value);
  if (req.method != "autorvo") cmd += " --method " + req.method;
  return cmd;
}

namespace gen {
namespace {
/// Builds the scene of a request: the checked request, the family's layout, the final checks.
std::unique_ptr<Build> build(const GeneratorRequest& req) {
  const FamilyEntry* entry = nullptr;
  std::vector<std::pair<std::string, double>> mix, knobs;
  checkRequest(req, entry, mix, knobs);
  auto b = std::make_unique<Build>(req, entry->family, std::move(mix), std::move(knobs));
  entry->build(*b);
  b->finish();
  return b;
}
}  // namespace
}  // namespace gen

GeneratedScene generateScene(const GeneratorRequest& req) {
  const std::unique_ptr<gen::Build> b = gen::build(req);
  GeneratedScene out;
  out.json = sceneToJson(b->scene);
  try {
    out.scene = parseScene(out.json, b->scene.name, builtinTypes());
  } catch (const InputErrors& e) {
    throw std::logic_error(std::string("scene generator bug: the scene does not load: ") +
                           e.errors().front().format());
  }
  out.zone = b->zone();
  out.zone_area = b->zoneArea();
  out.density = 100.0 * static_cast<double>(out.scene.agents.size()) / out.zone_area;
  return out;
}

std::string generateSceneJson(const GeneratorRequest& req) { return sceneToJson(gen::build(req)->scene); }

}  // namespace arvo
