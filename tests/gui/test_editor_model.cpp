// The editor's logic without a window: edits, undo/redo, selection, save, the simulation session
// (live parameters, reset, timeline), the CLI command and the inspection overlay.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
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
    // Angles as a scene file holds them (degrees): at most an ulp or two from the world's.
    CHECK(d->steer == fileAngle(a.state.phi));
    CHECK(std::abs(d->steer - a.state.phi) <= 1e-15);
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

// ---- regressions found by the GUI monkey (tests/gui/test_gui_monkey.cpp) ----

TEST_CASE("editor: Save refuses a scene the loader rejects and leaves the file as it was") {
  // Monkey seed 20261224, action 23: a goal dragged past the bounds was saved, and the file no
  // longer opened ("goal ... is outside the bounds").
  const fs::path dir = tempDir("save-invalid");
  const fs::path file = dir / "s.json";
  Editor ed;
  ed.open(scenePath("head-on.json"));
  ed.save(file.string());
  const std::string on_disk = [&] {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  ed.setGoal(0, {0.0, 50.5});
  CHECK(ed.validate().find("outside the bounds") != std::string::npos);
  CHECK_THROWS_AS(ed.save(), InputErrors);
  CHECK(ed.dirty());
  std::ifstream in(file);
  std::stringstream now;
  now << in.rdbuf();
  CHECK(now.str() == on_disk);
  // Overlapping agents too (a duplicate lands on its original's neighbour).
  ed.setGoal(0, {20.0, 0.0});
  ed.selectAgent(0);
  ed.moveSelected({38.0, 0.0});  // onto car 1
  CHECK_THROWS_AS(ed.save((dir / "t.json").string()), InputErrors);
  CHECK_FALSE(fs::exists(dir / "t.json"));
  ed.undo();
  ed.save((dir / "t.json").string());
  CHECK(loadScene((dir / "t.json").string(), builtinTypes()).agents.size() == 2);
  fs::remove_all(dir);
}

TEST_CASE("editor: nan, inf and huge typed values are refused, so the world can be built") {
  // Monkey seeds 2 and 5: "nan" or 1e300 typed into an obstacle vertex field reached Box2D (float
  // coordinates) and aborted the editor in ContactChecker (b2Body: position.IsValid()).
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = HUGE_VAL;
  Editor ed;
  ed.open(scenePath("bottleneck.json"));
  const std::string start = json(ed);
  CHECK_FALSE(ed.moveObstacleVertex(0, 0, {nan, 0.0}));
  CHECK_FALSE(ed.moveObstacleVertex(0, 0, {1e300, 0.0}));
  CHECK_FALSE(ed.insertObstacleVertex(0, 0, {0.0, inf}));
  CHECK_FALSE(ed.moveObstacle(0, {-inf, 0.0}));
  CHECK(ed.addObstacle(Polygon{{{0, 0}, {1, 0}, {nan, 1}}}) == -1);
  CHECK(ed.addAgent("car", {nan, 0.0}) == -1);
  CHECK_FALSE(ed.setBounds({-1e300, -10}, {10, 10}));
  ed.selectAgent(0);
  ed.moveSelected({kMaxMagnitude * 2, 0.0});
  ed.setHeading(0, nan);
  ed.setGoal(0, {0.0, -inf});
  CHECK_FALSE(ed.editAgent(0, "speed", [&](AgentDef& d) { d.speed = nan; }));
  CHECK_FALSE(ed.editType("car", "v_max", [&](AgentType& t) { t.v_max = inf; }));
  CHECK_FALSE(ed.editAgentOverride(0, [](AgentType& t) { t.width = 1e300; }));
  CHECK_FALSE(ed.setTypeCircle("car", 0, Circle{{0, 0}, inf}));
  ed.editScene("duration", [&](Scene& s) { s.duration = nan; });
  CHECK(json(ed) == start);
  CHECK_FALSE(ed.canUndo());  // refused edits leave no undo step
  Simulation sim;
  sim.load(ed.scene());  // aborted before the fix
  sim.run(3);
  // A file with coordinates beyond float range: the loader refuses it since 2026-12-24 (scene
  // coordinates are limited to +-1e6 m; building its world aborted in Box2D, in the editor and
  // in `autorvo run`), and the editor keeps its document.
  const fs::path dir = tempDir("far");
  std::ofstream(dir / "far.json")
      << R"({"schema_version": 1, "name": "far", "bounds": {"min": [-1e40, -1e40], "max": [1e40, 1e40]},
             "obstacles": [{"polygon": [[1e39, 0], [1.1e39, 0], [1.1e39, 1e38]]}],
             "agents": [{"type": "pedestrian", "position": [0, 0], "goal": [5, 0]}]})";
  CHECK_THROWS_AS(loadScene((dir / "far.json").string(), builtinTypes()), InputErrors);
  CHECK_THROWS_AS(ed.open((dir / "far.json").string()), InputErrors);
  CHECK(json(ed) == start);
  fs::remove_all(dir);
  // Finite values in range still go through.
  CHECK(ed.moveObstacleVertex(0, 0, {1.0, 2.0}));
  CHECK(ed.editAgent(0, "speed", [](AgentDef& d) { d.speed = 0.5; }));
}

TEST_CASE("editor: an edited angle survives save + open bit for bit") {
  // Monkey seed 2, action 267: heading 1.7263823921637513 rad came back 1.7263823921637516 (files
  // hold degrees; that radian value is degToRad of no double).
  const double h = 1.7263823921637513;
  REQUIRE(degToRad(radToDeg(h)) != h);
  CHECK(fileAngle(fileAngle(h)) == fileAngle(h));
  CHECK(std::abs(fileAngle(h) - h) < 1e-15);
  const fs::path dir = tempDir("angle");
  Editor ed;
  ed.open(scenePath("head-on.json"));
  ed.setHeading(1, h);
  REQUIRE(ed.editAgent(0, "steering", [](AgentDef& d) { d.steer = 0.3012345678901234; }));
  REQUIRE(ed.editType("car", "phi", [](AgentType& t) { t.phi_max = 1.7263823921637513 / 3; }));
  ed.save((dir / "a.json").string());
  Editor back;
  back.open((dir / "a.json").string());
  for (int i = 0; i < 2; ++i) {
    CHECK(back.scene().agents[i].heading == ed.scene().agents[i].heading);
    CHECK(back.scene().agents[i].steer == ed.scene().agents[i].steer);
  }
  const int car = typeIndexOf(ed.scene(), "car");
  CHECK(back.scene().types[car].phi_max == ed.scene().types[car].phi_max);
  // An angle that is a file angle already is kept as it is.
  CHECK(fileAngle(degToRad(98.5)) == degToRad(98.5));
  fs::remove_all(dir);
}

TEST_CASE("editor: per-agent types are kept in the loader's order and die with their agent") {
  // Monkey seeds 20261224 and 5: after overriding agent 3 then agent 1, the editor held
  // [..., "pedestrian#3", "pedestrian#1"] and a save + open gave them in agent order.
  const fs::path dir = tempDir("types");
  Editor ed;
  ed.open(scenePath("narrow-street.json"));
  REQUIRE(ed.editAgentOverride(3, [](AgentType& t) { t.v_max *= 0.9; }));
  REQUIRE(ed.editAgentOverride(1, [](AgentType& t) { t.v_max *= 0.8; }));
  std::vector<std::string> own;
  for (const AgentType& t : ed.scene().types)
    if (t.name.find('#') != std::string::npos) own.push_back(t.name);
  const std::string t1 = ed.findAgent(1)->type, t3 = ed.findAgent(3)->type;
  CHECK(own == std::vector<std::string>{t1, t3});
  ed.save((dir / "a.json").string());
  Editor back;
  back.open((dir / "a.json").string());
  REQUIRE(back.scene().types.size() == ed.scene().types.size());
  for (std::size_t i = 0; i < ed.scene().types.size(); ++i)
    CHECK(back.scene().types[i].name == ed.scene().types[i].name);
  // Start from the simulated state after agent 1 or 3 left the world: its type goes with it, so
  // a new agent given its id does not inherit its overrides.
  Simulation sim;
  sim.load(ed.scene());
  AgentId gone = -1;
  for (int i = 0; i < 3000 && gone < 0; ++i) {
    sim.step();
    for (AgentId id : {AgentId{1}, AgentId{3}}) {
      const auto& as = sim.world().agents();
      if (std::none_of(as.begin(), as.end(), [&](const Agent& a) { return a.id == id; })) gone = id;
    }
  }
  if (gone >= 0) {
    ed.startFromState(sim.world());
    CHECK(typeIndexOf(ed.scene(), gone == 1 ? t1 : t3) == -1);
  } else {
    MESSAGE("neither agent 1 nor 3 left narrow-street within 100 s; orphan check skipped");
  }
  fs::remove_all(dir);
}

TEST_CASE("editor: Ctrl+A selects every agent, whatever was selected") {
  // app.cpp toggled each agent (additive selectAgent), so Ctrl+A with one agent selected
  // deselected it.
  Editor ed;
  ed.open(scenePath("head-on.json"));
  ed.selectAgent(1);
  ed.selectAll();
  CHECK(ed.selectedAgents() == std::set<AgentId>{0, 1});
  ed.selectAll();
  CHECK(ed.selectedAgents() == std::set<AgentId>{0, 1});
}

TEST_CASE("editor: history keeps the last kUndoLimit steps") {
  Editor ed;
  ed.open(scenePath("head-on.json"));
  ed.selectAgent(0);
  std::string after3;
  for (std::size_t i = 0; i < Editor::kUndoLimit + 3; ++i) {
    ed.editAgent(0, "speed", [&](AgentDef& d) { d.speed = 0.001 * static_cast<double>(i + 1); });
    if (i == 2) after3 = json(ed);
  }
  CHECK(ed.undoDepth() == Editor::kUndoLimit);
  while (ed.undo()) {
  }
  CHECK(json(ed) == after3);  // the 3 oldest steps are gone
}
