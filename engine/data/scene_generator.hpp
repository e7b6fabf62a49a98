// Scene generator: randomised, valid-by-construction scenes of dense mixed traffic in a handful of
// families (open square, street, funnel, junctions, roundabout, shared space, corridor, car park).
// A scene is a pure function of its request. See docs/generator.md.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/scene.hpp"

namespace arvo {

/// One family-specific knob.
struct GeneratorKnob {
  std::string name, unit, doc;
  double def = 0, lo = 0, hi = 0;  ///< default and inclusive range, in `unit`
  bool integer = false;            ///< integer-valued (counts, directions); bools are integer 0..1
};

struct GeneratorFamily {
  std::string name;            ///< kebab-case, e.g. "open-square"
  std::string doc;             ///< one paragraph: the scene and where its conflict zone is
  bool has_obstacles = false;  ///< false for obstacle-free families (the suite reports them apart)
  int default_agents = 0;      ///< agents when the request gives neither agents nor density
  std::vector<GeneratorKnob> knobs;
  std::vector<std::pair<std::string, double>> default_mix;  ///< type name -> share
};

/// Every family, in a fixed order.
const std::vector<GeneratorFamily>& generatorFamilies();
/// The family of that name, or nullptr.
const GeneratorFamily* findGeneratorFamily(const std::string& name);

/// Limits every family accepts (requests outside them are InputErrors).
constexpr int kGeneratorMaxAgents = 400;
constexpr double kGeneratorMaxDensity = 8.0;  ///< agents per 100 m^2 of the conflict zone

struct GeneratorRequest {
  std::string family;
  std::uint64_t seed = 1;
  int agents = 0;      ///< 0: from density, else the family default; else in [1, kGeneratorMaxAgents]
  /// Agents per 100 m^2 of the family's conflict zone (every generated agent starts in it or
  /// crosses it, so agents = round(density x zone area / 100)); 0: unused. Ignored when agents > 0.
  double density = 0;
  std::vector<std::pair<std::string, double>> mix;   ///< type name -> share (>= 0); empty: default
  std::vector<std::pair<std::string, double>> knobs; ///< knob name -> value; missing: default
  std::string method = "autorvo";  ///< written to the scene; the caller checks the name
};

/// The scene as JSON text (schema_version 1, loadable by parseScene), a pure function of `req`.
/// Bad requests (unknown family/knob/type, value out of range, NaN, infeasible count) throw
/// InputErrors naming the offending option.
std::string generateSceneJson(const GeneratorRequest& req);

/// What generateSceneJson wrote, with the facts the generator used (for tests and reports).
struct GeneratedScene {
  Scene scene;                 ///< parsed back from `json`
  std::string json;
  std::vector<Polygon> zone;   ///< conflict zone as pieces that do not overlap (m)
  double zone_area = 0.0;      ///< m^2
  double density = 0.0;        ///< agents per 100 m^2 of the zone
};
GeneratedScene generateScene(const GeneratorRequest& req);

/// The `autorvo generate ...` arguments that reproduce `req` (family, seed and every option the
/// request sets, in a canonical order), without --out.
std::string generatorCommand(const GeneratorRequest& req);

/// Clearance the generator and its tests demand (m).
constexpr double kGeneratorBodyMargin = 0.3;      ///< between two agents' bodies at the start
constexpr double kGeneratorObstacleMargin = 0.3;  ///< between a body and an obstacle
/// A route round the obstacles must exist with this clearance beyond half the agent's width
/// (= AutoRVO's default autorvo.roadmap_margin, so its roadmap finds the same route).
constexpr double kGeneratorRouteMargin = 0.3;

}  // namespace arvo
