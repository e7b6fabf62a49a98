// What the editor viewport shows, as a renderer RenderScene: the simulation frame being shown
// (the edited scene itself at step 0), trails from the timeline, selection rings and the
// inspector overlays. Plain data (no GL), so tests can check what would be drawn.
#pragma once
#include <set>

#include "autorvo/inspection_overlay.hpp"
#include "engine/render/render_scene.hpp"
#include "gui/simulation.hpp"

namespace arvo::gui {

struct ViewOptions {
  render::OverlayOptions agents;            ///< bounding disks, neighbour links, ids
  InspectionOverlayOptions inspection;      ///< drawn for the inspected agent
  bool inspect = true;                      ///< draw the inspection overlay at all
  double trails_s = 3.0;                    ///< trail length (s) from the timeline; 0 = none
};

/// Fills `out` (clears it first). `inspection` may be null or empty (agent == -1).
void buildView(const Simulation& sim, const std::set<AgentId>& selection,
               const Inspection* inspection, const ViewOptions& options, render::RenderScene& out);

}  // namespace arvo::gui
