#include "autorvo/inspection_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/core/kinematics.hpp"

namespace arvo {

namespace {

using render::Rgba;

constexpr Rgba kFree{0.15f, 0.70f, 0.25f, 1.f};
constexpr Rgba kOccluded{0.90f, 0.15f, 0.12f, 1.f};
constexpr Rgba kGoalRay{0.55f, 0.05f, 0.05f, 1.f};
constexpr Rgba kPreferredRay{0.10f, 0.35f, 0.95f, 1.f};
constexpr Rgba kNeighbour{0.95f, 0.55f, 0.05f, 0.9f};
constexpr Rgba kRejectSpeed{0.55f, 0.55f, 0.55f, 0.9f};
constexpr Rgba kRejectCollision{0.85f, 0.10f, 0.10f, 0.9f};
constexpr Rgba kChosen{0.f, 0.f, 0.f, 1.f};

Rgba withAlpha(Rgba c, float a) {
  c.a = a;
  return c;
}

Vec2 dirOf(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Circular sector apex -> arc between relative angles lo..hi (about 2 degrees per arc step).
// Convex (the fan spans at most pi), so the renderer's fan triangulation from vertex 0 is exact.
render::OverlayPolygon sector(const FanFrame& f, double radius, double lo, double hi, Rgba c) {
  render::OverlayPolygon poly;
  poly.colour = c;
  poly.vertices.push_back(f.apex);
  const int steps = std::max(1, static_cast<int>(std::ceil((hi - lo) / 0.035)));
  for (int k = 0; k <= steps; ++k) {
    const double a = f.heading + lo + (hi - lo) * k / steps;
    poly.vertices.push_back(f.apex + radius * dirOf(a));
  }
  return poly;
}

void sectorOutline(const FanFrame& f, double radius, double lo, double hi, Rgba c,
                   render::RenderScene& out) {
  const render::OverlayPolygon p = sector(f, radius, lo, hi, c);
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const Vec2 a = p.vertices[i], b = p.vertices[(i + 1) % p.vertices.size()];
    out.overlay_lines.push_back({a, b, c, 1.0f});
  }
}

Vec2 polygonCentroid(const Polygon& poly) {
  Vec2 s;
  for (const Vec2& v : poly.vertices) s = s + v;
  return poly.vertices.empty() ? s : (1.0 / poly.vertices.size()) * s;
}

}  // namespace

Rgba costColour(double t) {
  if (!(t >= 0.0)) t = 0.0;
  if (t > 1.0) t = 1.0;
  // Three-stop ramp (approximately plasma): dark blue, magenta, yellow.
  const Rgba c0{0.05f, 0.03f, 0.53f, 1.f}, c1{0.80f, 0.28f, 0.47f, 1.f}, c2{0.94f, 0.98f, 0.13f, 1.f};
  const Rgba& a = t < 0.5 ? c0 : c1;
  const Rgba& b = t < 0.5 ? c1 : c2;
  const float u = static_cast<float>(t < 0.5 ? 2.0 * t : 2.0 * t - 1.0);
  return {a.r + (b.r - a.r) * u, a.g + (b.g - a.g) * u, a.b + (b.b - a.b) * u, 1.f};
}

Rgba candidateColour(const InspectedCandidate& c, double cost_lo, double cost_hi) {
  if (!c.feasible)
    return c.reason == RejectReason::Collision ? kRejectCollision : kRejectSpeed;
  const double span = cost_hi - cost_lo;
  return costColour(span > 0.0 && std::isfinite(c.cost) ? (c.cost - cost_lo) / span : 0.0);
}

void addInspectionOverlay(const Inspection& ins, const Snapshot& snap,
                          const InspectionOverlayOptions& o, render::RenderScene& out) {
  if (ins.agent < 0) return;
  const Agent* self = nullptr;
  if (snap.agents)
    for (const Agent& a : *snap.agents)
      if (a.id == ins.agent) self = &a;
  const Vec2 centre = self ? footprintCentreOf(snap.typeOf(*self), self->state) : ins.fan.apex;
  const FanFrame& f = ins.fan;
  const double horizon = o.sample_horizon < 0.0 ? ins.horizon : o.sample_horizon;
  // A candidate's footprint centre after `horizon` of its constant controls.
  auto predicted = [&](const InspectedCandidate& c) -> Vec2 {
    if (!self || !(horizon > 0.0)) return c.position_tau;
    const AgentType& t = snap.typeOf(*self);
    if (ins.pedestrian || t.motion == MotionModel::Pedestrian)
      return centre + (c.v * horizon) * dirOf(c.steer);
    return footprintCentreOf(t, integrateArc(self->state, t.wheelbase, c.v, c.steer, horizon));
  };
  const double radius = o.fan_radius > 0.0 ? o.fan_radius : f.range;

  if (o.fans && radius > 0.0) {
    for (const FanGap& g : ins.gaps)
      if (g.hi > g.lo)
        out.overlay_polygons.push_back(
            sector(f, radius, g.lo, g.hi, withAlpha(g.free ? kFree : kOccluded, o.fan_alpha)));
    for (const Occlusion& oc : ins.occlusions)
      if (oc.hi > oc.lo)
        out.overlay_polygons.push_back(
            sector(f, radius, oc.lo, oc.hi, withAlpha(kOccluded, o.fan_alpha)));
  }
  if (o.fans_later && radius > 0.0)
    for (const FanGap& g : ins.gaps_later)
      if (g.free && g.hi > g.lo)
        sectorOutline(f, 0.8 * radius, g.lo, g.hi, withAlpha(kFree, 0.8f), out);

  if (o.neighbours && snap.agents) {
    for (const InspectedNeighbour& n : ins.neighbours) {
      Vec2 p;
      if (n.obstacle) {
        if (!snap.obstacles || n.index < 0 ||
            n.index >= static_cast<int>(snap.obstacles->size()))
          continue;
        p = polygonCentroid((*snap.obstacles)[static_cast<std::size_t>(n.index)]);
      } else {
        if (n.index < 0 || n.index >= static_cast<int>(snap.agents->size())) continue;
        const Agent& a = (*snap.agents)[static_cast<std::size_t>(n.index)];
        p = footprintCentreOf(snap.typeOf(a), a.state);
      }
      out.overlay_lines.push_back({centre, p, kNeighbour, 1.5f});
    }
  }

  if (o.directions && radius > 0.0) {
    out.overlay_lines.push_back({f.apex, f.apex + radius * dirOf(ins.goal_direction), kGoalRay, 2.0f});
    // Routed round obstacles: the corner h aims at, joined to the agent.
    if (ins.path_remaining > 0.0) {
      out.overlay_lines.push_back({f.apex, ins.target, kGoalRay, 1.0f});
      out.overlay_disks.push_back({Circle{ins.target, 0.3}, kGoalRay, false, 2.0f});
    }
    out.overlay_lines.push_back(
        {f.apex, f.apex + 0.85 * radius * dirOf(ins.preferred_direction), kPreferredRay, 2.5f});
  }

  if (o.samples) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const InspectedCandidate& c : ins.candidates)
      if (c.feasible && std::isfinite(c.cost)) {
        lo = std::min(lo, c.cost);
        hi = std::max(hi, c.cost);
      }
    // Rejected first, so the feasible (coloured) ones are drawn on top.
    for (int pass = 0; pass < 2; ++pass)
      for (const InspectedCandidate& c : ins.candidates)
        if (c.feasible == (pass == 1))
          out.overlay_points.push_back(
              {predicted(c), candidateColour(c, lo, hi),
               c.feasible ? o.sample_px : 0.8f * o.sample_px});
  }

  if (o.chosen && ins.chosen >= 0 && ins.chosen < static_cast<int>(ins.candidates.size())) {
    const InspectedCandidate& c = ins.candidates[static_cast<std::size_t>(ins.chosen)];
    const Vec2 p = predicted(c);
    out.overlay_lines.push_back({centre, p, kChosen, 1.5f});
    out.overlay_points.push_back({p, kChosen, 2.2f * o.sample_px});
    out.overlay_points.push_back({p, {1.f, 1.f, 1.f, 1.f}, 1.1f * o.sample_px});
  }

  if (o.labels) {
    char text[160];
    const InspectedCandidate* c =
        ins.chosen >= 0 && ins.chosen < static_cast<int>(ins.candidates.size())
            ? &ins.candidates[static_cast<std::size_t>(ins.chosen)]
            : nullptr;
    std::snprintf(text, sizeof text, "%s v=%.2f %s=%.1fdeg %d/%zu ok",
                  behaviourName(ins.behaviour), c ? c->v : 0.0, ins.pedestrian ? "th" : "phi",
                  c ? c->steer * 57.29577951308232 : 0.0, ins.feasible_count,
                  ins.candidates.size());
    out.overlay_labels.push_back({centre + Vec2{0.5, -0.5}, text, {0.f, 0.f, 0.f, 1.f}});
  }
}

void inspectAgents(Method& method, const World& world, const std::vector<AgentId>& agents,
                   std::vector<Inspection>& inspections) {
  const Snapshot snap = world.snapshot();
  method.prepare(snap);
  inspections.clear();
  auto run = [&](std::size_t i) {
    Inspection ins;
    method.decide(snap, i, &ins);
    inspections.push_back(std::move(ins));
  };
  const std::vector<Agent>& all = world.agents();
  if (agents.empty()) {
    for (std::size_t i = 0; i < all.size(); ++i) run(i);
    return;
  }
  for (AgentId id : agents) {
    std::size_t i = 0;
    while (i < all.size() && all[i].id != id) ++i;
    if (i < all.size()) run(i);
    else inspections.emplace_back();
  }
}

int addWorldInspectionOverlays(Method& method, const World& world,
                               const std::vector<AgentId>& agents,
                               const InspectionOverlayOptions& options, render::RenderScene& out) {
  std::vector<Inspection> inspections;
  inspectAgents(method, world, agents, inspections);
  const Snapshot snap = world.snapshot();
  int n = 0;
  for (const Inspection& ins : inspections) {
    if (ins.agent < 0) continue;
    addInspectionOverlay(ins, snap, options, out);
    ++n;
  }
  return n;
}

}  // namespace arvo
