#include "gui/scene_view.hpp"

#include <algorithm>

#include "engine/core/kinematics.hpp"

namespace arvo::gui {

void buildView(const Simulation& sim, const std::set<AgentId>& selection,
               const Inspection* inspection, const ViewOptions& o, render::RenderScene& out) {
  const World& world = sim.world();
  const Scene& scene = sim.scene();
  out = render::RenderScene{};
  render::beginScene(out, world.types(), world.obstacles(),
                     render::ViewRect{scene.bounds_min, scene.bounds_max});
  const Frame& frame = sim.shown();
  out.time = frame.time;
  out.caption = scene.name + " / " + sim.method();
  const std::vector<AgentType>& types = world.types();

  if (o.trails_s > 0.0) {
    render::TrailHistory trails(o.trails_s);
    const auto& tl = sim.timeline();
    for (int k = 0; k <= sim.cursor(); ++k) {
      const Frame& f = tl[static_cast<std::size_t>(k)];
      if (f.time < frame.time - o.trails_s) continue;
      for (const Agent& a : f.agents)
        trails.add(a.id, a.type_index, f.time, footprintCentreOf(types[a.type_index], a.state));
    }
    trails.appendTo(frame.time, out);
  }
  for (const Agent& a : frame.agents) {
    const AgentType& t = types[a.type_index];
    render::addAgent(out, t, a.type_index, a.id, footprintCentreOf(t, a.state), a.state.theta,
                     a.reached_goal ? std::optional<Vec2>() : std::optional<Vec2>(a.goal),
                     a.goal_tolerance);
  }
  render::addAgentOverlays(out, types, o.agents);
  for (const Agent& a : frame.agents) {
    if (!selection.count(a.id)) continue;
    const AgentType& t = types[a.type_index];
    out.overlay_disks.push_back({Circle{footprintCentreOf(t, a.state), t.bounding_radius + 0.3},
                                 {1.0f, 0.55f, 0.0f, 1.f}, false});
  }
  if (o.inspect && inspection && inspection->agent >= 0 && sim.atLiveEnd())
    addInspectionOverlay(*inspection, world.snapshot(), o.inspection, out);
}

}  // namespace arvo::gui
