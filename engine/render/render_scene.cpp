#include "engine/render/render_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "engine/core/contact_check.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::render {

Camera Camera::fit(const ViewRect& view, int w, int h, double margin_px) {
  Camera c;
  c.width = w;
  c.height = h;
  c.centre = {0.5 * (view.min.x + view.max.x), 0.5 * (view.min.y + view.max.y)};
  const double usable_w = std::max(1.0, w - 2.0 * margin_px);
  const double usable_h = std::max(1.0, h - 2.0 * margin_px);
  const double vw = std::max(view.width(), 1e-6), vh = std::max(view.height(), 1e-6);
  c.pixels_per_metre = std::min(usable_w / vw, usable_h / vh);
  return c;
}

Rgba typeColour(const AgentType& type) {
  return {type.color[0], type.color[1], type.color[2], 1.f};
}

void RenderScene::clearFrame() {
  agents.clear();
  tuples.clear();
  trails.clear();
  trail_points.clear();
  overlay_polygons.clear();
  overlay_disks.clear();
  overlay_lines.clear();
  overlay_points.clear();
  overlay_labels.clear();
  overlay_polygons_top.clear();
  overlay_lines_top.clear();
  std::fill(type_present.begin(), type_present.end(), false);
}

std::string OverlayOptions::parse(const std::string& list) {
  *this = OverlayOptions{};
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty() || item == "none") continue;
    if (item == "disks") bounding_disks = true;
    else if (item == "links") neighbour_links = true;
    else if (item == "ids") ids = true;
    else if (item == "fans") fans = true;
    else if (item == "samples") samples = true;
    else
      return "unknown overlay '" + item + "' (expected a comma-separated list of: disks, links, "
             "ids, fans, samples)";
  }
  return "";
}

void TrailHistory::add(AgentId id, int type_index, double t, Vec2 p) {
  if (!(window_ > 0.0)) return;
  Track& track = tracks_[id];
  track.type_index = type_index;
  track.samples.push_back({t, p});
}

void TrailHistory::prune(double t) {
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    auto& s = it->second.samples;
    while (!s.empty() && s.front().t < t - window_) s.pop_front();
    if (s.empty())
      it = tracks_.erase(it);
    else
      ++it;
  }
}

void TrailHistory::appendTo(double t, RenderScene& scene) const {
  if (!(window_ > 0.0)) return;
  for (const auto& [id, track] : tracks_) {
    (void)id;
    RenderTrail trail;
    trail.type_index = track.type_index;
    trail.first_point = static_cast<std::uint32_t>(scene.trail_points.size());
    for (const Sample& s : track.samples) {
      if (s.t < t - window_ || s.t > t) continue;
      const double age = std::clamp((t - s.t) / window_, 0.0, 1.0);
      scene.trail_points.push_back({s.p, static_cast<float>(age)});
    }
    trail.point_count =
        static_cast<std::uint32_t>(scene.trail_points.size()) - trail.first_point;
    if (trail.point_count >= 2)
      scene.trails.push_back(trail);
    else
      scene.trail_points.resize(trail.first_point);
  }
}

void beginScene(RenderScene& scene, const std::vector<AgentType>& types,
                const std::vector<Polygon>& obstacles, const std::optional<ViewRect>& bounds) {
  scene = RenderScene{};
  for (const AgentType& t : types) scene.types.push_back({t.name, typeColour(t)});
  scene.type_present.assign(types.size(), false);
  scene.bounds = bounds;
  scene.obstacles = obstacles;
  for (const Polygon& poly : obstacles) {
    for (const auto& tri : triangulatePolygon(poly))
      scene.obstacle_triangles.push_back(
          {poly.vertices[tri[0]], poly.vertices[tri[1]], poly.vertices[tri[2]]});
  }
}

void addAgent(RenderScene& scene, const AgentType& type, int type_index, AgentId id,
              Vec2 centre, double heading, const std::optional<Vec2>& goal,
              double goal_tolerance) {
  RenderAgent a;
  a.id = id;
  a.type_index = type_index;
  a.centre = centre;
  a.heading = heading;
  // Body-frame origin from the footprint centre: the inverse of footprintCentreOf.
  const Pose pose{centre - rotate(type.footprintCentre(), heading), heading};
  double front = type.footprintCentre().x;
  for (const Circle& c : type.shape.circles) front = std::max(front, c.c.x + c.r);
  a.nose = pose.apply({front, 0.0});
  a.first_tuple = static_cast<std::uint32_t>(scene.tuples.size());
  for (const Tuple& t : type.shape.tuples()) {
    scene.tuples.push_back({{pose.apply(t.a.c), t.a.r}, {pose.apply(t.b.c), t.b.r}});
  }
  a.tuple_count = static_cast<std::uint32_t>(scene.tuples.size()) - a.first_tuple;
  if (goal && norm(*goal - centre) > goal_tolerance) {
    a.has_goal = true;
    a.goal = *goal;
  }
  if (type_index >= 0 && static_cast<std::size_t>(type_index) < scene.type_present.size())
    scene.type_present[type_index] = true;
  scene.agents.push_back(a);
}

void addAgentOverlays(RenderScene& scene, const std::vector<AgentType>& types,
                      const OverlayOptions& overlays) {
  auto radiusOf = [&](const RenderAgent& a) {
    return (a.type_index >= 0 && static_cast<std::size_t>(a.type_index) < types.size())
               ? types[a.type_index].bounding_radius
               : 1.0;
  };
  if (overlays.bounding_disks) {
    for (const RenderAgent& a : scene.agents)
      scene.overlay_disks.push_back({{a.centre, radiusOf(a)}, {0.35f, 0.35f, 0.35f, 0.8f}, false});
  }
  if (overlays.neighbour_links) {
    // Sort by x so each agent only scans a window of candidates (deterministic order).
    std::vector<int> order(scene.agents.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int i, int j) {
      const double xi = scene.agents[i].centre.x, xj = scene.agents[j].centre.x;
      return xi < xj || (xi == xj && i < j);
    });
    double max_r = 0.0;
    for (const RenderAgent& a : scene.agents) max_r = std::max(max_r, radiusOf(a));
    for (std::size_t u = 0; u < order.size(); ++u) {
      const RenderAgent& a = scene.agents[order[u]];
      for (std::size_t w = u + 1; w < order.size(); ++w) {
        const RenderAgent& b = scene.agents[order[w]];
        if (b.centre.x - a.centre.x > 2 * max_r + overlays.link_range) break;
        const double gap = norm(b.centre - a.centre) - radiusOf(a) - radiusOf(b);
        if (gap <= overlays.link_range)
          scene.overlay_lines.push_back({a.centre, b.centre, {0.55f, 0.2f, 0.7f, 0.6f}, 1.0f});
      }
    }
  }
  if (overlays.ids) {
    for (const RenderAgent& a : scene.agents)
      scene.overlay_labels.push_back({a.centre, std::to_string(a.id), {0.1f, 0.1f, 0.1f, 1.f}});
  }
}

void buildFrame(const World& world, const TrailHistory* trails, const OverlayOptions& overlays,
                RenderScene& scene) {
  scene.clearFrame();
  scene.time = world.time();
  for (const Agent& a : world.agents()) {
    const AgentType& type = world.types()[a.type_index];
    // The same expression the CSV writer records, so re-renders get identical inputs.
    const Vec2 c = footprintCentreOf(type, a.state);
    addAgent(scene, type, a.type_index, a.id, c, a.state.theta, a.goal, a.goal_tolerance);
  }
  if (trails) trails->appendTo(scene.time, scene);
  addAgentOverlays(scene, world.types(), overlays);
}

std::vector<Tyre> tyreLayout(const AgentType& type) {
  std::vector<Tyre> out;
  if (type.motion != MotionModel::Car) return out;
  const double L = type.wheelbase;
  const double len = std::clamp(0.25 * L, 0.35, 0.7);
  const double w = std::clamp(0.3 * len, 0.08, 0.22);
  // Tyres just inside the body's side, like the paper's drawing.
  const double side = std::max(0.0, 0.5 * type.width - 0.5 * w - 0.05);
  if (type.name == "bicycle") {
    out.push_back({{0.0, 0.0}, len, w, false});
    out.push_back({{L, 0.0}, len, w, true});
  } else if (type.name == "tricycle") {
    out.push_back({{0.0, side}, len, w, false});
    out.push_back({{0.0, -side}, len, w, false});
    out.push_back({{L, 0.0}, len, w, true});
  } else {
    for (double y : {side, -side}) {
      out.push_back({{0.0, y}, len, w, false});
      out.push_back({{L, y}, len, w, true});
    }
  }
  return out;
}

void addTyres(RenderScene& scene, const AgentType& type, Vec2 centre, double heading, double steer,
              const Rgba& colour) {
  const Pose pose{centre - rotate(type.footprintCentre(), heading), heading};
  for (const Tyre& t : tyreLayout(type)) {
    const double a = heading + (t.steered ? steer : 0.0);
    const Vec2 u{std::cos(a), std::sin(a)}, n{-u.y, u.x};
    const Vec2 c = pose.apply(t.centre);
    const Vec2 hu = u * (0.5 * t.length), hn = n * (0.5 * t.width);
    scene.overlay_polygons_top.push_back({{c - hu - hn, c + hu - hn, c + hu + hn, c - hu + hn}, colour});
  }
}

void addArrow(RenderScene& scene, Vec2 from, Vec2 to, const Rgba& colour, float width_px,
              double head_m, bool top) {
  auto& lines = top ? scene.overlay_lines_top : scene.overlay_lines;
  const Vec2 d = to - from;
  const double len = norm(d);
  if (!(len > 1e-9)) return;
  const Vec2 u = d * (1.0 / len);
  const double h = std::min(head_m, 0.5 * len);
  lines.push_back({from, to, colour, width_px});
  lines.push_back({to, to - rotate(u, 0.4887) * h, colour, width_px});
  lines.push_back({to, to - rotate(u, -0.4887) * h, colour, width_px});
}

void addPolyline(RenderScene& scene, const std::vector<Vec2>& points, const Rgba& colour,
                 float width_px, bool top) {
  auto& lines = top ? scene.overlay_lines_top : scene.overlay_lines;
  for (std::size_t i = 1; i < points.size(); ++i)
    lines.push_back({points[i - 1], points[i], colour, width_px});
}

std::vector<std::pair<int, int>> overlappingDisks(const RenderScene& scene,
                                                  const std::vector<AgentType>& types) {
  std::vector<std::pair<int, int>> out;
  auto radiusOf = [&](const RenderAgent& a) {
    return (a.type_index >= 0 && static_cast<std::size_t>(a.type_index) < types.size())
               ? types[a.type_index].bounding_radius
               : 0.0;
  };
  for (std::size_t i = 0; i < scene.agents.size(); ++i)
    for (std::size_t j = i + 1; j < scene.agents.size(); ++j) {
      const RenderAgent& a = scene.agents[i];
      const RenderAgent& b = scene.agents[j];
      if (norm(b.centre - a.centre) < radiusOf(a) + radiusOf(b))
        out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  return out;
}

ViewRect fitAgentsAndGoals(const World& world, const ViewRect& fallback) {
  const double inf = std::numeric_limits<double>::infinity();
  ViewRect r{{inf, inf}, {-inf, -inf}};
  auto grow = [&r](Vec2 p) {
    r.min.x = std::min(r.min.x, p.x);
    r.min.y = std::min(r.min.y, p.y);
    r.max.x = std::max(r.max.x, p.x);
    r.max.y = std::max(r.max.y, p.y);
  };
  double pad = 0.0;
  for (const Agent& a : world.agents()) {
    const AgentType& type = world.types()[a.type_index];
    grow(footprintCentreOf(type, a.state));
    grow(a.goal);
    pad = std::max(pad, type.bounding_radius);
  }
  for (const Polygon& poly : world.obstacles())
    for (Vec2 v : poly.vertices) grow(v);
  if (!(r.max.x >= r.min.x) || !(r.max.y >= r.min.y)) return fallback;
  const double extent = std::max(r.width(), r.height());
  pad += 0.05 * extent + 1.0;
  r.min -= Vec2{pad, pad};
  r.max += Vec2{pad, pad};
  return r;
}

namespace {
bool parseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}
}  // namespace

std::string parseViewRect(const std::string& text, ViewRect& out) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double d = 0;
    if (!parseDouble(item, d)) return "--view expects x0,y0,x1,y1 in metres, got '" + text + "'";
    v.push_back(d);
  }
  if (v.size() != 4) return "--view expects four numbers x0,y0,x1,y1, got '" + text + "'";
  out.min = {std::min(v[0], v[2]), std::min(v[1], v[3])};
  out.max = {std::max(v[0], v[2]), std::max(v[1], v[3])};
  if (!out.valid()) return "--view rectangle '" + text + "' has zero width or height";
  return "";
}

std::string parseImageSize(const std::string& text, int& width, int& height) {
  const auto x = text.find_first_of("xX");
  const std::string msg = "--size expects WxH with each side in [16, 16384] pixels, got '" + text + "'";
  if (x == std::string::npos) return msg;
  double w = 0, h = 0;
  if (!parseDouble(text.substr(0, x), w) || !parseDouble(text.substr(x + 1), h)) return msg;
  if (w != std::floor(w) || h != std::floor(h) || w < 16 || h < 16 || w > 16384 || h > 16384)
    return msg;
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return "";
}

}  // namespace arvo::render
