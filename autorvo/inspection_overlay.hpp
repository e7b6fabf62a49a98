// Turns an AutoRVO decision record (arvo::Inspection) into the renderer's overlay primitives:
// fan spaces, the goal direction h and the preferred direction d°, neighbour links, every sampled
// candidate at its predicted position coloured by cost, and the chosen one highlighted.
//
// Layering: library arvo_inspection_overlay = arvo_methods + the plain-data half of arvo_render
// (render_scene.hpp). It calls no renderer function and includes no GL header, so the GUI
// (libOpenGL), the headless tool (libOSMesa) and figure scripts can all use it; linking the static
// arvo_render archive pulls in no GL object because nothing here references renderer.cpp.
#pragma once
#include <vector>

#include "autorvo/inspection.hpp"
#include "engine/render/render_scene.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// What addInspectionOverlay draws. Colours are fixed (see docs/gui.md for the legend).
struct InspectionOverlayOptions {
  bool fans = true;         ///< fan spaces now: free gaps green, occluded intervals red
  bool fans_later = false;  ///< the kappa-ahead fan spaces, as outlines only
  bool directions = true;   ///< h (goal direction, dark red) and d° (preferred, blue) rays
  bool neighbours = true;   ///< lines to the neighbours the decision considered (orange)
  bool samples = true;      ///< every candidate at its predicted position at t = tau
  bool chosen = true;       ///< the chosen candidate: ring, and a line from the agent
  bool labels = false;      ///< a short text label (behaviour, chosen v / steer, feasible count)
  float fan_alpha = 0.22f;  ///< opacity of the fan fills, in [0, 1]
  float sample_px = 2.5f;   ///< candidate point radius (px)
  /// Fan radius drawn (m); <= 0: the inspection's own D_n (fan.range).
  double fan_radius = 0.0;
  /// Where candidates are drawn: at the footprint centre predicted after this many seconds of
  /// the candidate's constant (v, phi) arc (pedestrians: straight at theta) from the agent's
  /// current state. < 0: the decision's horizon H_c; 0: the recorded position at t = tau
  /// (candidates then crowd within centimetres of the agent).
  double sample_horizon = -1.0;
};

/// Colours used for candidates (exposed for legends and tests).
render::Rgba candidateColour(const InspectedCandidate& c, double cost_lo, double cost_hi);
/// Sequential map for t in [0, 1]: dark blue (low cost) -> magenta -> yellow (high cost).
render::Rgba costColour(double t);

/// Appends the overlay of one decision to `out`. `snap` is the snapshot the decision was made
/// from (neighbour positions). Does nothing for an empty inspection (agent == -1).
void addInspectionOverlay(const Inspection& ins, const Snapshot& snap,
                          const InspectionOverlayOptions& options, render::RenderScene& out);

/// Runs `method` on the world's current snapshot with an inspection for each listed agent
/// (empty list: every agent) and fills `inspections` (same order; agent == -1 where the method
/// filled nothing, e.g. CND and ORCA). Calls method.prepare() first, so a fresh instance works.
void inspectAgents(Method& method, const World& world, const std::vector<AgentId>& agents,
                   std::vector<Inspection>& inspections);

/// inspectAgents + addInspectionOverlay for each. Returns how many agents produced an overlay.
int addWorldInspectionOverlays(Method& method, const World& world,
                               const std::vector<AgentId>& agents,
                               const InspectionOverlayOptions& options, render::RenderScene& out);

}  // namespace arvo
