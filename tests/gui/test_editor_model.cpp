// The editor's logic without a window: edits, undo/redo, selection, save, the simulation session
// (live parameters, reset, timeline), the CLI command and the inspection overlay.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "autorvo/inspection_overlay.hpp"
#include "autorvo/registry.hpp"
#include "gui/editor_model.hpp"
#include "gui/scene_view.hpp"
#include "gui/simulation.hpp"

namespace fs = std::filesystem;
using namespace arvo;
using namespace arvo::gui;

namespace {

std::string scenePath(const std::string& name) {
  return std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name;
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("autorvo-gui-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string json(const Editor& e) { return sceneToJson(e.scene()); }

}  // namespace

TEST_CASE("editor: placing an agent, undo and redo restore the scene exactly") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  const std::string before = json(ed);
  CHECK_FALSE(ed.dirty());
  const AgentId id = ed.addAgent("pedestrian", {1, 2}, 0.5);
  CHECK(id == 2);
  CHECK(ed.dirty());
  CHECK(ed.selectedAgents() == std::set<AgentId>{id});
  const AgentDef* a = ed.findAgent(id);
  REQUIRE(a);
  CHECK(a->type == "pedestrian");
  CHECK(a->goal.x == doctest::Approx(1 + 10 * std::cos(0.5)));
  const std::string after = json(ed);
  REQUIRE(ed.undo());
  CHECK(json(ed) == before);
  CHECK_FALSE(ed.dirty());  // back at the saved state
  REQUIRE(ed.redo());
  CHECK(json(ed) == after);
  CHECK_FALSE(ed.redo());
  CHECK_THROWS(ed.addAgent("spaceship", {0, 0}));
}

TEST_CASE("editor: start from the simulated state, then undo back to the scene") {
  Editor ed;
  ed.open(scenePath("narrow-street.json"));
  const std::string before = json(ed);
  ed.selectAgent(6);  // a pedestrian that has crossed the street by t = 12 s
  ed.selectAgent(1, true);
  Simulation sim;
  sim.load(ed.scene());
  sim.run(360);  // 12 s
  const World& w = sim.world();
  REQUIRE(w.agents().size() < ed.scene().agents.size());  // some are at their goals
  ed.startFromState(w);
  CHECK(ed.scene().agents.size() == w.agents().size());
  CHECK(ed.scene().duration == doctest::Approx(60.0 - 12.0));
  CHECK(ed.selectedAgents() == std::set<AgentId>{1});
  for (const Agent& a : w.agents()) {
    const AgentDef* d = ed.findAgent(a.id);
    REQUIRE(d);
    CHECK(d->speed == a.state.v);
    CHECK(d->steer == a.state.phi);
    CHECK(d->goal == a.goal);
  }
  CHECK(ed.validate().empty());  // the state is a loadable scene (steer_deg, backing speeds)
  CHECK(ed.path().empty());      // Save asks for a new name instead of overwriting the scene
  CHECK(ed.undoLabel() == "start from t = 12.00 s");
  REQUIRE(ed.undo());
  CHECK(json(ed) == before);
}

TEST_CASE("editor: a drag is one undo step, and a new edit clears redo") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  const std::string start = json(ed);
  ed.selectAgent(0);
  for (int i = 0; i < 10; ++i) ed.moveSelected({0.5, 0.0});
  ed.endMerge();
  CHECK(ed.findAgent(0)->position.x == doctest::Approx(-15.0));
  CHECK(ed.findAgent(0)->goal.x == doctest::Approx(20.0));  // goals stay unless asked
  ed.moveSelected({0, 1}, true);
  ed.endMerge();
  CHECK(ed.findAgent(0)->goal.y == doctest::Approx(1.0));
  ed.undo();
  ed.undo();
  CHECK(json(ed) == start);
  CHECK(ed.canRedo());
  ed.setGoal(1, {3, 4});
  CHECK_FALSE(ed.canRedo());
  for (double g = 0; g < 5; g += 1) ed.setGoal(1, {g, g});  // merged with the previous goal edit
  ed.endMerge();
  ed.setHeading(1, 1.0);
  CHECK(ed.findAgent(1)->heading == doctest::Approx(1.0));
  ed.undo();  // heading
  ed.undo();  // the whole goal drag
  CHECK(json(ed) == start);
}

TEST_CASE("editor: click and box selection, delete and duplicate (with per-agent types)") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  // Car 0: footprint centre (-20, 0), body 4.5 m long, heading +x.
  ed.selectAt({-18.5, 0.3});
  CHECK(ed.selectedAgents() == std::set<AgentId>{0});
  ed.selectAt({0, 0});
  CHECK(ed.selectedAgents().empty());
  ed.selectBox({-30, -5}, {30, 5});
  CHECK(ed.selectedAgents().size() == 2);
  ed.selectAgent(1);
  REQUIRE(ed.editAgentOverride(1, [](AgentType& t) { t.v_max = 6.0; }));
  CHECK(ed.findAgent(1)->type == "car#1");
  CHECK(ed.duplicateSelected({0, 5}) == 1);
  const AgentId copy = *ed.selectedAgents().begin();
  CHECK(copy == 2);
  CHECK(ed.findAgent(copy)->type == "car#2");
  CHECK(ed.findAgent(copy)->position.y == doctest::Approx(5.0));
  // The override survives a save/load round trip.
  Scene reparsed = parseScene(json(ed), "mem", builtinTypes());
  CHECK(reparsed.agents.size() == 3);
  CHECK(reparsed.types[typeIndexOf(reparsed, "car#2")].v_max == doctest::Approx(6.0));
  ed.selectBox({-30, -5}, {30, 6});
  CHECK(ed.deleteSelected() == 3);
  CHECK(ed.scene().agents.empty());
  CHECK(typeIndexOf(ed.scene(), "car#1") == -1);  // per-agent types go with their agents
  ed.undo();
  CHECK(ed.scene().agents.size() == 3);
  CHECK(typeIndexOf(ed.scene(), "car#1") >= 0);
}

TEST_CASE("editor: agent types and their CTMAT circles can be edited and undone") {
  Editor ed;
  const std::string start = json(ed);
  REQUIRE(ed.addType("bus", "car"));
  CHECK_FALSE(ed.addType("bus", "car"));
  CHECK_FALSE(ed.addType("a#b", "car"));
  const int n = static_cast<int>(ed.scene().types[typeIndexOf(ed.scene(), "bus")].shape.circles.size());
  REQUIRE(ed.addTypeCircle("bus", Circle{{6.0, 0.0}, 1.0}));
  REQUIRE(ed.addTypeEdge("bus", 0, n));
  CHECK_FALSE(ed.addTypeEdge("bus", 0, n));  // already joined
  REQUIRE(ed.setTypeCircle("bus", n, Circle{{6.5, 0.0}, 1.25}));
  const AgentType& bus = ed.scene().types[typeIndexOf(ed.scene(), "bus")];
  CHECK(bus.shape.circles.back().r == doctest::Approx(1.25));
  const std::size_t edges = bus.shape.edges.size();
  // Removing circle 0 drops its edges and renumbers the rest.
  REQUIRE(ed.removeTypeCircle("bus", 0));
  const AgentType& bus2 = ed.scene().types[typeIndexOf(ed.scene(), "bus")];
  CHECK(bus2.shape.circles.size() == static_cast<std::size_t>(n));
  CHECK(bus2.shape.edges.size() < edges);
  for (auto e : bus2.shape.edges) {
    CHECK(e.first < n);
    CHECK(e.second < n);
  }
  REQUIRE(ed.editType("bus", "v", [](AgentType& t) { t.v_max = 9.0; }));
  CHECK(ed.validate() == "");
  ed.addAgent("bus", {0, 0});
  Scene reparsed = parseScene(json(ed), "mem", builtinTypes());
  CHECK(reparsed.types[typeIndexOf(reparsed, "bus")].v_max == doctest::Approx(9.0));
  while (ed.undo()) {
  }
  CHECK(json(ed) == start);
}

TEST_CASE("editor: obstacle polygons and world bounds") {
  Editor ed;
  const int ob = ed.addObstacle(Polygon{{{0, 0}, {4, 0}, {4, 2}, {0, 2}}});
  CHECK(ob == 0);
  CHECK(ed.addObstacle(Polygon{{{0, 0}, {1, 1}}}) == -1);
  CHECK(ed.obstacleAt({1, 1}) == 0);
  CHECK(ed.obstacleAt({10, 10}) == -1);
  REQUIRE(ed.insertObstacleVertex(0, 1, {5, 1}));
  CHECK(ed.scene().obstacles[0].vertices.size() == 5);
  REQUIRE(ed.moveObstacleVertex(0, 2, {6, 1}));
  ed.endMerge();
  CHECK(ed.scene().obstacles[0].vertices[2].x == doctest::Approx(6.0));
  REQUIRE(ed.removeObstacleVertex(0, 2));
  REQUIRE(ed.removeObstacleVertex(0, 0));
  CHECK_FALSE(ed.removeObstacleVertex(0, 0));  // a polygon keeps 3 vertices
  REQUIRE(ed.moveObstacle(0, {1, 1}));
  ed.endMerge();
  CHECK_FALSE(ed.setBounds({0, 0}, {-1, 5}));
  REQUIRE(ed.setBounds({-20, -10}, {20, 10}));
  CHECK(ed.validate() == "");
  ed.selectObstacle(0);
  CHECK(ed.deleteSelected() == 1);
  CHECK(ed.scene().obstacles.empty());
  int steps = 0;
  while (ed.undo()) ++steps;
  CHECK(steps == 8);
  CHECK(ed.scene().obstacles.empty());
  CHECK(ed.scene().bounds_max.x == doctest::Approx(50.0));
}

TEST_CASE("editor: save writes the scene atomically and clears the unsaved flag") {
  const fs::path dir = tempDir("save");
  Editor ed;
  CHECK_THROWS_AS(ed.save(), std::runtime_error);  // no path yet
  ed.addAgent("bicycle", {3, 4}, 0.0);
  ed.setGoal(0, {10, 4});
  ParamSet p = ed.scene().params;
  REQUIRE_FALSE(p.set("autorvo.a", 2.5).has_value());
  ed.setSceneParams(p);
  const fs::path file = dir / "s.json";
  ed.save(file.string());
  CHECK_FALSE(ed.dirty());
  CHECK(ed.path() == file.string());
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename() == "s.json");  // no temp left
  Scene back = loadScene(file.string(), builtinTypes());
  REQUIRE(back.agents.size() == 1);
  CHECK(back.agents[0].type == "bicycle");
  CHECK(back.agents[0].goal.x == doctest::Approx(10.0));
  CHECK(back.params.get("autorvo.a") == doctest::Approx(2.5));
  ed.moveSelected({1, 0});
  CHECK(ed.dirty());
  ed.undo();
  CHECK_FALSE(ed.dirty());
  // A failed open keeps the document.
  CHECK_THROWS_AS(ed.open((dir / "missing.json").string()), InputErrors);
  CHECK(ed.scene().agents.size() == 1);
  CHECK_THROWS(ed.save((dir / "no" / "such" / "dir" / "x.json").string()));
  fs::remove_all(dir);
}

TEST_CASE("simulation: two values of weight a give different trajectories") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  auto run = [&](double a) {
    Simulation sim;
    sim.load(ed.scene());
    REQUIRE(sim.setParam("autorvo.a", a) == "");
    sim.run(90);
    return sim.world().stateHash();
  };
  const std::uint64_t h1 = run(1.0), h1b = run(1.0), h5 = run(8.0);
  CHECK(h1 == h1b);  // deterministic
  CHECK(h1 != h5);
  Simulation sim;
  sim.load(ed.scene());
  CHECK(sim.setParam("autorvo.a", -1.0) != "");  // out of range: refused with a message
}

TEST_CASE("simulation: a live parameter takes effect from the next control step") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation a, b;
  a.load(ed.scene());
  b.load(ed.scene());
  a.run(31);
  b.run(31);
  REQUIRE(a.world().stateHash() == b.world().stateHash());
  REQUIRE(b.setParam("autorvo.a", 10.0) == "");
  CHECK(a.world().stateHash() == b.world().stateHash());  // nothing changes retroactively
  a.run(60);
  b.run(60);
  CHECK(a.world().stateHash() != b.world().stateHash());
}

TEST_CASE("simulation: reset returns exactly to the edited scene, scrub and replay are exact") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation sim;
  sim.load(ed.scene());
  const std::uint64_t h0 = sim.world().stateHash();
  sim.run(40);
  CHECK(sim.world().stateHash() != h0);
  CHECK(sim.timeline().size() == 41);
  sim.reset(ed.scene());
  CHECK(sim.world().stateHash() == h0);
  CHECK(sim.world().stepCount() == 0);
  // Run 30, change a at step 30... no: change a at step 12, then scrub back to 20 and step.
  sim.run(12);
  REQUIRE(sim.setParam("autorvo.a", 6.0) == "");
  sim.run(18);
  sim.scrub(20);
  CHECK_FALSE(sim.atLiveEnd());
  CHECK(sim.shown().step == 20);
  sim.step();  // replays 0..20 with the same parameter change, then steps to 21
  Simulation ref;
  ref.load(ed.scene());
  ref.run(12);
  REQUIRE(ref.setParam("autorvo.a", 6.0) == "");
  ref.run(9);
  CHECK(sim.world().stepCount() == 21);
  CHECK(sim.world().stateHash() == ref.world().stateHash());
  CHECK(sim.timeline().size() == 22);
  CHECK(sim.atLiveEnd());
}

TEST_CASE("simulation: the copied CLI command names method, seed, steps and changed parameters") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation sim;
  sim.load(ed.scene());
  REQUIRE(sim.setMethod("cnd"));
  CHECK_FALSE(sim.setMethod("warp"));
  REQUIRE(sim.setParam("autorvo.a", 3.5) == "");
  sim.run(30);
  const std::string cmd = sim.cliCommand("scenes/head-on.json");
  CHECK(cmd.rfind("autorvo run scenes/head-on.json --method cnd --seed 1 --steps 30", 0) == 0);
  CHECK(cmd.find("--set autorvo.a=3.5") != std::string::npos);
  CHECK(cmd.find("autorvo.b=") == std::string::npos);  // unchanged values are not repeated
  CHECK(sim.cliCommand("my scene.json").find("'my scene.json'") != std::string::npos);
}

TEST_CASE("inspection overlay: an agent routed round the bottleneck's wall shows its corner") {
  Editor ed;
  ed.open(scenePath("bottleneck.json"));
  Simulation sim;
  sim.load(ed.scene());
  int routed = 0;
  for (std::size_t i = 0; i < sim.world().agents().size(); ++i) {
    Inspection ins;
    REQUIRE(sim.inspect(sim.world().agents()[i].id, ins));
    render::RenderScene rs;
    addInspectionOverlay(ins, sim.world().snapshot(), InspectionOverlayOptions{}, rs);
    const bool ring = std::any_of(rs.overlay_disks.begin(), rs.overlay_disks.end(), [&](const auto& d) {
      return norm(d.circle.c - ins.target) < 1e-9;
    });
    CHECK(ring == (ins.path_remaining > 0.0));  // a ring at the corner exactly when routed
    routed += ins.path_remaining > 0.0 ? 1 : 0;
  }
  CHECK(routed > 0);  // some start with the wall between them and their goal
}

TEST_CASE("inspection overlay: fans, candidates coloured by cost and the chosen sample") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation sim;
  sim.load(ed.scene());
  sim.run(30);  // the cars see each other
  Inspection ins;
  REQUIRE(sim.inspect(0, ins));
  REQUIRE(ins.agent == 0);
  REQUIRE_FALSE(ins.candidates.empty());
  render::RenderScene rs;
  InspectionOverlayOptions o;
  addInspectionOverlay(ins, sim.world().snapshot(), o, rs);
  CHECK(rs.overlay_polygons.size() >= ins.gaps.size());
  // Every candidate is a point, plus two for the chosen one's highlight.
  CHECK(rs.overlay_points.size() == ins.candidates.size() + (ins.chosen >= 0 ? 2 : 0));
  CHECK(rs.overlay_lines.size() >= 2 + ins.neighbours.size());
  bool any_green = false;
  for (const auto& p : rs.overlay_polygons) any_green |= p.colour.g > p.colour.r;
  CHECK(any_green == std::any_of(ins.gaps.begin(), ins.gaps.end(), [](const FanGap& g) { return g.free; }));
  // Cost colour ramps from dark blue to yellow; rejected reasons have their own colours.
  CHECK(costColour(0).b > costColour(0).r);
  CHECK(costColour(1).r > costColour(1).b);
  InspectedCandidate c;
  c.feasible = false;
  c.reason = RejectReason::Collision;
  CHECK(candidateColour(c, 0, 1).r > 0.8f);
  // Toggles off: nothing drawn.
  render::RenderScene none;
  InspectionOverlayOptions off{};
  off.fans = off.directions = off.neighbours = off.samples = off.chosen = false;
  addInspectionOverlay(ins, sim.world().snapshot(), off, none);
  CHECK(none.overlay_polygons.empty());
  CHECK(none.overlay_points.empty());
  // Methods without an inspector leave the record empty.
  REQUIRE(sim.setMethod("orca"));
  Inspection other;
  REQUIRE(sim.inspect(0, other));
  CHECK(other.agent == -1);
}

TEST_CASE("scene view: the edited scene at step 0, the selection ring and the inspection") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  Simulation sim;
  sim.load(ed.scene());
  ViewOptions vo;
  render::RenderScene rs;
  buildView(sim, {}, nullptr, vo, rs);
  CHECK(rs.agents.size() == 2);
  CHECK(rs.overlay_disks.empty());
  sim.run(30);
  Inspection ins;
  sim.inspect(1, ins);
  buildView(sim, {1}, &ins, vo, rs);
  CHECK(rs.overlay_disks.size() == 1);
  CHECK_FALSE(rs.overlay_points.empty());
  CHECK(rs.trails.size() == 2);
  sim.scrub(3);  // scrubbed: no stale inspection drawn
  buildView(sim, {1}, &ins, vo, rs);
  CHECK(rs.overlay_points.empty());
}
