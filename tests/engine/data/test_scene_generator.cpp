// The scene generator: every family's scenes are valid by construction (they load, nobody
// overlaps anybody or an obstacle, everything is inside the bounds, every goal is reachable
// round the obstacles for the agent's width) and are a pure function of the request.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/kinematics.hpp"
#include "engine/core/roadmap.hpp"
#include "engine/data/scene_generator.hpp"

using namespace arvo;

namespace {

/// Seeds per family: 1,000, or AUTORVO_GENERATOR_SEEDS. Under AddressSanitizer (the asan preset
/// is an unoptimised build, about 20x slower here) 25, so its run stays well under a minute.
int seedCount() {
  if (const char* env = std::getenv("AUTORVO_GENERATOR_SEEDS")) return std::max(1, std::atoi(env));
#if defined(__SANITIZE_ADDRESS__)
  return 25;
#else
  return 1000;
#endif
}

PlacedShape bodyOf(const Scene& s, const AgentDef& a) {
  for (const AgentType& t : s.types)
    if (t.name == a.type)
      return placeShape(t.shape, {a.position - rotate(t.footprintCentre(), a.heading), a.heading});
  FAIL("unknown type " << a.type);
  return {};
}

const AgentType& typeOf(const Scene& s, const AgentDef& a) {
  for (const AgentType& t : s.types)
    if (t.name == a.type) return t;
  throw std::logic_error("unknown type");
}

bool inside(const Scene& s, Vec2 p) {
  return p.x >= s.bounds_min.x && p.x <= s.bounds_max.x && p.y >= s.bounds_min.y &&
         p.y <= s.bounds_max.y;
}

bool segmentMeetsPolygon(Vec2 a, Vec2 b, const Polygon& poly) {
  if (pointInPolygon(poly, a) || pointInPolygon(poly, b)) return true;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i)
    if (segmentsIntersect(a, b, poly.vertices[i], poly.vertices[(i + 1) % n])) return true;
  return false;
}

/// A parked vehicle gets out: straight 0-4 m, then a quarter turn at full lock either way, its
/// body at least 5 cm from every obstacle all along.
bool drivesOut(const Scene& s, const AgentType& t, Vec2 rear0, double heading, double radius) {
  const Vec2 dir = unitFromAngle(heading);
  // Only obstacles within reach of the manoeuvre (4 m straight, then the turning circle), each
  // with a bounding circle for a quick reject per pose.
  const double reach = 4.0 + 2.0 * radius + t.bounding_radius + 2.0 * t.length();
  std::vector<std::pair<const Polygon*, Circle>> near;
  for (const Polygon& poly : s.obstacles) {
    if (polygonSignedDistance(poly, rear0) >= reach) continue;
    Vec2 lo = poly.vertices[0], hi = poly.vertices[0];
    for (const Vec2 v : poly.vertices) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
    }
    near.push_back({&poly, {(lo + hi) * 0.5, 0.5 * norm(hi - lo)}});
  }
  auto clear = [&](Vec2 rear, double theta) {
    const PlacedShape body = placeShape(t.shape, {rear, theta});
    for (const auto& [poly, bound] : near)
      if (norm(bound.c - body.bound.c) < bound.r + body.bound.r + 0.05 &&
          shapePolygonSignedDistance(body, *poly) < 0.05)
        return false;
    return true;
  };
  for (double straight = 0.0; straight <= 4.0; straight += 0.5) {
    bool line = true;
    for (double d = 0.25; d <= straight + 1e-9 && line; d += 0.25) line = clear(rear0 + dir * d, heading);
    if (!line) return false;
    for (const double side : {1.0, -1.0}) {
      bool ok = true;
      for (int step = 1; step <= 30 && ok; ++step) {
        const double angle = 0.5 * kPi * step / 30.0;
        ok = clear(rear0 + dir * straight +
                       (dir * std::sin(angle) + perp(dir) * (side * (1.0 - std::cos(angle)))) * radius,
                   heading + side * angle);
      }
      if (ok) return true;
    }
  }
  return false;
}

/// Every validity property of one generated scene; returns "" or the first problem.
std::string problems(const GeneratedScene& g) {
  const Scene& s = g.scene;
  char buf[256];
  if (!s.params.getBool("world.remove_at_goal")) return "goals are not sinks";
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const AgentDef& a = s.agents[i];
    if (!inside(s, a.position) || !inside(s, a.goal)) return "agent outside the bounds";
    const PlacedShape body = bodyOf(s, a);
    for (const Polygon& poly : s.obstacles)
      if (shapePolygonSignedDistance(body, poly) < kGeneratorObstacleMargin - 1e-9) {
        std::snprintf(buf, sizeof buf, "agent %lld within the margin of an obstacle",
                      static_cast<long long>(a.id));
        return buf;
      }
    for (std::size_t j = i + 1; j < s.agents.size(); ++j) {
      const PlacedShape other = bodyOf(s, s.agents[j]);
      if (norm(body.bound.c - other.bound.c) > body.bound.r + other.bound.r + 1.0) continue;
      if (shapeSeparation(body, other) < kGeneratorBodyMargin - 1e-9) {
        std::snprintf(buf, sizeof buf, "agents %lld and %lld closer than the margin",
                      static_cast<long long>(a.id), static_cast<long long>(s.agents[j].id));
        return buf;
      }
    }
    if (!(a.preferred_speed > 0.0) || a.preferred_speed > typeOf(s, a).v_max)
      return "preferred speed out of range";
  }
  // Nobody starts inside another's braking distance head-on: two agents facing each other, each
  // in the other's path, are farther apart nose to nose than both braking distances (0.5 s
  // reaction, then b_max).
  auto braking = [](const AgentType& t, double v) { return 0.5 * v + v * v / (2.0 * t.b_max); };
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const AgentDef& a = s.agents[i];
    const AgentType& ta = typeOf(s, a);
    const Vec2 da = unitFromAngle(a.heading);
    for (std::size_t j = i + 1; j < s.agents.size(); ++j) {
      const AgentDef& b = s.agents[j];
      const AgentType& tb = typeOf(s, b);
      const Vec2 db = unitFromAngle(b.heading);
      if (dot(da, db) >= -0.5) continue;
      const Vec2 rel = b.position - a.position;
      if (dot(rel, da) <= 0.0 || dot(-rel, db) <= 0.0) continue;  // not ahead of each other
      const double lanes = 0.5 * (ta.width + tb.width);
      if (std::abs(cross(da, rel)) > lanes || std::abs(cross(db, rel)) > lanes) continue;  // beside
      const double gap = norm(rel) - 0.5 * (ta.length() + tb.length());
      if (gap <= braking(ta, a.speed) + braking(tb, b.speed)) {
        std::snprintf(buf, sizeof buf, "agents %lld and %lld start head-on within braking distance",
                      static_cast<long long>(a.id), static_cast<long long>(b.id));
        return buf;
      }
    }
  }
  // Routes round the obstacles for each type's width, inside the bounds; their free-flow time
  // fits in the duration; each route starts in or crosses the conflict zone.
  std::map<std::string, Roadmap> maps;
  double slowest = 0.0;
  for (const AgentDef& a : s.agents) {
    const AgentType& t = typeOf(s, a);
    auto it = maps.find(t.name);
    if (it == maps.end())
      it = maps.emplace(t.name, Roadmap(s.obstacles, 0.5 * t.width + kGeneratorRouteMargin)).first;
    const std::vector<Vec2> path = it->second.route(a.position, a.goal);
    if (path.empty()) {
      std::snprintf(buf, sizeof buf, "agent %lld (%s) cannot reach its goal",
                    static_cast<long long>(a.id), a.type.c_str());
      return buf;
    }
    double length = 0.0;
    bool crosses = false;
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (!inside(s, path[k])) return "a route leaves the bounds";
      if (k == 0) continue;
      length += norm(path[k] - path[k - 1]);
      for (const Polygon& piece : g.zone) crosses = crosses || segmentMeetsPolygon(path[k - 1], path[k], piece);
    }
    if (!crosses) {
      std::snprintf(buf, sizeof buf, "agent %lld never enters the conflict zone",
                    static_cast<long long>(a.id));
      return buf;
    }
    // Vehicles face along their route: moving ones can follow it forwards (its point 2 R + 2 m
    // on lies on a forward arc no tighter than the turning radius R), parked ones drive out.
    if (t.motion == MotionModel::Car) {
      const double radius = turningRadius(t.phi_max, t.wheelbase);
      const Vec2 rear = a.position - rotate(t.footprintCentre(), a.heading);
      bool ok = false;
      if (a.speed > 0.0) {
        const Vec2 rel = rotate(pointAlong(path, 2.0 * radius + 2.0) - rear, -a.heading);
        ok = rel.x > 0.0 && (std::abs(rel.y) < 1e-9 || normSq(rel) / (2.0 * std::abs(rel.y)) >= radius);
      } else {
        ok = drivesOut(s, t, rear, a.heading, radius);
      }
      if (!ok) {
        std::snprintf(buf, sizeof buf, "vehicle %lld cannot follow its route from its start pose",
                      static_cast<long long>(a.id));
        return buf;
      }
    }
    slowest = std::max(slowest, length / a.preferred_speed);
  }
  if (!(s.duration >= 1.5 * slowest) || !std::isfinite(s.duration)) return "duration too short";
  return "";
}

GeneratorRequest request(const std::string& family, std::uint64_t seed) {
  GeneratorRequest r;
  r.family = family;
  r.seed = seed;
  return r;
}

}  // namespace

TEST_CASE("generator: the family table is complete and documented") {
  const auto& families = generatorFamilies();
  CHECK(families.size() >= 2);
  for (const GeneratorFamily& f : families) {
    CAPTURE(f.name);
    CHECK(findGeneratorFamily(f.name) == &f);
    CHECK(f.doc.find("Conflict zone") != std::string::npos);
    CHECK(f.default_agents > 0);
    double total = 0.0;
    for (const auto& [type, share] : f.default_mix) total += share;
    CHECK(total == doctest::Approx(1.0));
    for (const GeneratorKnob& k : f.knobs) {
      CHECK_FALSE(k.doc.empty());
      CHECK(k.lo <= k.def);
      CHECK(k.def <= k.hi);
    }
  }
}

/// Worker threads for the many-seed test (scenes do not depend on the thread): 2, or
/// AUTORVO_TEST_THREADS.
int workerCount() {
  if (const char* env = std::getenv("AUTORVO_TEST_THREADS")) return std::max(1, std::atoi(env));
  return 2;
}

TEST_CASE("generator: 1,000 seeds per family load, keep their margins and bounds, reach their "
          "goals and are identical on a second call") {
  const int seeds = seedCount();
  const int workers = workerCount();
  const char* only = std::getenv("AUTORVO_GENERATOR_FAMILY");  // one family, for profiling
  for (const GeneratorFamily& f : generatorFamilies()) {
    if (only && f.name != only) continue;
    const auto t0 = std::chrono::steady_clock::now();
    // Each worker takes every workers-th seed and keeps its first problem; doctest's
    // assertions stay on this thread.
    std::vector<std::string> problem(static_cast<std::size_t>(workers));
    std::vector<long> agents(static_cast<std::size_t>(workers), 0);
    auto work = [&](int w) {
      for (int seed = 1 + w; seed <= seeds && problem[static_cast<std::size_t>(w)].empty(); seed += workers) {
        const std::string where = f.name + " seed " + std::to_string(seed) + ": ";
        std::string& why = problem[static_cast<std::size_t>(w)];
        try {
          const GeneratorRequest req = request(f.name, static_cast<std::uint64_t>(seed));
          // g.scene is g.json as parseScene reads it (which checks overlaps and bounds itself).
          const GeneratedScene g = generateScene(req);
          if (g.scene.name != f.name + "-s" + std::to_string(seed)) why = where + "name";
          else if (g.scene.seed != static_cast<std::uint64_t>(seed)) why = where + "seed";
          else if (g.scene.description.find(generatorCommand(req)) == std::string::npos)
            why = where + "description without the command";
          else if (const std::string p = problems(g); !p.empty()) why = where + p;
          else if (generateSceneJson(req) != g.json) why = where + "a second call differs";
          agents[static_cast<std::size_t>(w)] += static_cast<long>(g.scene.agents.size());
        } catch (const std::exception& e) {
          why = where + e.what();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
    work(0);
    for (std::thread& t : pool) t.join();
    long total = 0;
    for (int w = 0; w < workers; ++w) {
      CHECK_MESSAGE(problem[static_cast<std::size_t>(w)].empty(), problem[static_cast<std::size_t>(w)]);
      total += agents[static_cast<std::size_t>(w)];
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE(f.name << ": " << seeds << " seeds, " << total << " agents, " << s << " s on " << workers
                   << " threads");
  }
}

TEST_CASE("generator: the same request gives the same JSON on four threads at once") {
  for (const GeneratorFamily& f : generatorFamilies()) {
    const GeneratorRequest req = request(f.name, 77);
    const std::string want = generateSceneJson(req);
    std::vector<std::string> got(4);
    std::vector<std::thread> pool;
    for (std::size_t k = 0; k < got.size(); ++k)
      pool.emplace_back([&, k] { got[k] = generateSceneJson(req); });
    for (std::thread& t : pool) t.join();
    for (const std::string& g : got) CHECK_MESSAGE(g == want, f.name);
  }
}

TEST_CASE("generator: every family generates and validates at 4 agents per 100 m^2") {
  for (const GeneratorFamily& f : generatorFamilies()) {
    for (const std::uint64_t seed : {1u, 2u, 3u, 1000u, 1001u}) {
      CAPTURE(f.name);
      CAPTURE(seed);
      GeneratorRequest req = request(f.name, seed);
      req.density = 4.0;
      const GeneratedScene g = generateScene(req);
      CHECK(static_cast<double>(g.scene.agents.size()) ==
            std::round(4.0 * g.zone_area / 100.0));
      CHECK(std::abs(g.density - 4.0) * g.zone_area / 100.0 <= 0.5);
      const std::string why = problems(g);
      CHECK_MESSAGE(why.empty(), why);
      // All four types, mixed, in every family's default mix but the corridor's.
      std::map<std::string, int> count;
      for (const AgentDef& a : g.scene.agents) ++count[a.type];
      CHECK(count.size() == f.default_mix.size());
    }
  }
}

TEST_CASE("generator: the mix sets the type counts by largest remainder") {
  GeneratorRequest req = request("open-square", 5);
  req.agents = 10;
  req.mix = {{"car", 0.25}, {"pedestrian", 0.75}};
  const GeneratedScene g = generateScene(req);
  int cars = 0, walkers = 0;
  for (const AgentDef& a : g.scene.agents) (a.type == "car" ? cars : walkers) += 1;
  CHECK(cars == 3);  // 2.5 and 7.5: the tie goes to the first type given
  CHECK(walkers == 7);
  CHECK(g.scene.agents.size() == 10);
}

TEST_CASE("generator: knobs and seeds change the scene, the request order of knobs does not") {
  GeneratorRequest a = request("open-square", 7);
  GeneratorRequest b = request("open-square", 8);
  CHECK(generateSceneJson(a) != generateSceneJson(b));
  a.knobs = {{"directions", 2}, {"turn_share", 0.5}};
  b = a;
  b.seed = 7;
  b.knobs = {{"turn_share", 0.5}, {"directions", 2}};
  CHECK(generateSceneJson(a) == generateSceneJson(b));
  CHECK(generatorCommand(a) == generatorCommand(b));
  CHECK(generatorCommand(a) == "autorvo generate open-square --seed 7 --knob directions=2 --knob turn_share=0.5");
  // Two directions: agents enter from two sides only.
  const Scene s = generateScene(a).scene;
  std::map<int, int> sides;
  for (const AgentDef& d : s.agents) {
    const Vec2 p = d.position;
    sides[std::abs(p.x) > std::abs(p.y) ? (p.x < 0 ? 0 : 2) : (p.y < 0 ? 1 : 3)]++;
  }
  CHECK(sides.size() == 2);
}

TEST_CASE("generator: bad requests are InputErrors naming the option") {
  auto message = [](const GeneratorRequest& r) -> std::string {
    try {
      generateSceneJson(r);
    } catch (const InputErrors& e) {
      std::string all;
      for (const InputError& err : e.errors()) all += err.format() + "\n";
      return all;
    }
    return "";
  };
  GeneratorRequest r = request("open-squar", 1);
  CHECK(message(r).find("unknown family 'open-squar'") != std::string::npos);
  r = request("open-square", 1);
  r.knobs = {{"direction", 3}};
  CHECK(message(r).find("--knob direction: unknown knob") != std::string::npos);
  r.knobs = {{"directions", 5}};
  CHECK(message(r).find("--knob directions: expected an integer in [2, 4]") != std::string::npos);
  r.knobs = {{"directions", 2.5}};
  CHECK(message(r).find("--knob directions: expected an integer") != std::string::npos);
  r.knobs = {{"turn_share", std::numeric_limits<double>::quiet_NaN()}};
  CHECK(message(r).find("--knob turn_share: expected a number in [0, 1]") != std::string::npos);
  r.knobs = {};
  r.mix = {{"cra", 1.0}};
  CHECK(message(r).find("--mix cra: unknown type 'cra'") != std::string::npos);
  r.mix = {{"car", -1.0}};
  CHECK(message(r).find("--mix car: expected a share >= 0") != std::string::npos);
  r.mix = {{"car", 0.0}};
  CHECK(message(r).find("--mix: expected at least one share > 0") != std::string::npos);
  r.mix = {};
  r.agents = kGeneratorMaxAgents + 1;
  CHECK(message(r).find("--agents: expected 1 to") != std::string::npos);
  r.agents = 0;
  r.density = std::numeric_limits<double>::quiet_NaN();
  CHECK(message(r).find("--density") != std::string::npos);
  r.density = 0.01;  // less than one agent in the square
  CHECK(message(r).find("--density: 0.01 per 100 m^2") != std::string::npos);
  r.density = 2.0;
  r.agents = 10;
  CHECK(message(r).find("either --agents or --density") != std::string::npos);
  // Several problems at once are all reported.
  r = request("open-square", 1);
  r.knobs = {{"directions", 9}, {"bogus", 1}};
  const std::string both = message(r);
  CHECK(both.find("directions") != std::string::npos);
  CHECK(both.find("bogus") != std::string::npos);
}
