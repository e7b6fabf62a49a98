#include <doctest/doctest.h>

#include <cmath>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/core/scene.hpp"

using namespace arvo;

namespace {

const std::string kSourceDir = AUTORVO_SOURCE_DIR;

const AgentType* findType(const std::vector<AgentType>& types, const std::string& name) {
  for (const AgentType& t : types)
    if (t.name == name) return &t;
  return nullptr;
}

/// Parses or fails the test with every error message.
Scene parseOk(const std::string& text, const std::string& file = "test.json") {
  try {
    return parseScene(text, file, builtinTypes());
  } catch (const InputErrors& e) {
    FAIL_CHECK("unexpected errors:\n" << e.what());
    throw;
  }
}

/// The errors of a scene that must not parse.
std::vector<InputError> parseErrors(const std::string& text, const std::string& file = "test.json") {
  try {
    parseScene(text, file, builtinTypes());
  } catch (const InputErrors& e) {
    return e.errors();
  }
  FAIL_CHECK("scene parsed but should not have:\n" << text);
  return {};
}

bool hasPointer(const std::vector<InputError>& errors, const std::string& pointer,
                const std::string& message_part = "") {
  for (const InputError& e : errors)
    if (e.pointer == pointer && e.message.find(message_part) != std::string::npos) return true;
  return false;
}

std::string listErrors(const std::vector<InputError>& errors) {
  std::string out;
  for (const InputError& e : errors) out += "  " + e.format() + "\n";
  return out;
}

void checkSameType(const AgentType& a, const AgentType& b) {
  INFO("type " << a.name);
  CHECK(a.name == b.name);
  CHECK(a.motion == b.motion);
  REQUIRE(a.shape.circles.size() == b.shape.circles.size());
  for (std::size_t i = 0; i < a.shape.circles.size(); ++i) {
    CHECK(a.shape.circles[i].c == b.shape.circles[i].c);
    CHECK(a.shape.circles[i].r == b.shape.circles[i].r);
  }
  CHECK(a.shape.edges == b.shape.edges);
  CHECK(a.wheelbase == b.wheelbase);
  CHECK(a.width == b.width);
  CHECK(a.body_x_min == b.body_x_min);
  CHECK(a.body_x_max == b.body_x_max);
  CHECK(a.bounding_radius == b.bounding_radius);
  CHECK(a.v_max == b.v_max);
  CHECK(a.a_max == b.a_max);
  CHECK(a.b_max == b.b_max);
  CHECK(a.a_turn_max == b.a_turn_max);
  CHECK(a.v_reverse == b.v_reverse);
  CHECK(a.phi_max == b.phi_max);
  CHECK(a.phi_rate_max == b.phi_rate_max);
  CHECK(a.type_code == b.type_code);
  CHECK(a.color == b.color);
}

/// Exact equality of everything a scene file carries. Headings read from files round-trip
/// exactly; radians set in code may not have an exact degree double, so `heading_tolerance`.
void checkSameScene(const Scene& a, const Scene& b, double heading_tolerance = 0.0) {
  CHECK(a.schema_version == b.schema_version);
  CHECK(a.name == b.name);
  CHECK(a.description == b.description);
  CHECK(a.seed == b.seed);
  CHECK(a.dt == b.dt);
  CHECK(a.control_interval == b.control_interval);
  CHECK(a.duration == b.duration);
  CHECK(a.bounds_min == b.bounds_min);
  CHECK(a.bounds_max == b.bounds_max);
  CHECK(a.method == b.method);
  CHECK(a.params == b.params);
  REQUIRE(a.obstacles.size() == b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    REQUIRE(a.obstacles[i].vertices.size() == b.obstacles[i].vertices.size());
    for (std::size_t k = 0; k < a.obstacles[i].vertices.size(); ++k)
      CHECK(a.obstacles[i].vertices[k] == b.obstacles[i].vertices[k]);
  }
  REQUIRE(a.types.size() == b.types.size());
  for (std::size_t i = 0; i < a.types.size(); ++i) checkSameType(a.types[i], b.types[i]);
  REQUIRE(a.agents.size() == b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const AgentDef &x = a.agents[i], &y = b.agents[i];
    INFO("agent " << i);
    CHECK(x.id == y.id);
    CHECK(x.type == y.type);
    CHECK(x.position == y.position);
    if (heading_tolerance == 0.0) CHECK(x.heading == y.heading);
    else CHECK(std::fabs(x.heading - y.heading) <= heading_tolerance);
    CHECK(x.speed == y.speed);
    CHECK(x.goal == y.goal);
    CHECK(x.goal_tolerance == y.goal_tolerance);
    CHECK(x.preferred_speed == y.preferred_speed);
  }
}

const char* kRichScene = R"({
  "schema_version": 1,
  "name": "rich",
  "description": "every kind of entry, for the round trip",
  "seed": 18446744073709551615,
  "dt": 0.02,
  "control_interval": 0.1,
  "duration": 12.5,
  "bounds": {"min": [-30, -20], "max": [40, 25]},
  "obstacles": [
    {"polygon": [[10, 10], [12, 10], [12, 14], [10, 14]]},
    {"polygon": [[-25, -15], [-20, -15], [-22.5, -11.3]]}
  ],
  "types": {
    "bus": {"base": "car", "shape": {"circles": [[0.5, 0, 1.25], [6.5, 0, 1.25]], "edges": [[0, 1]]},
            "wheelbase": 6.0, "width": 2.5, "body_x_min": -0.75, "body_x_max": 7.75,
            "bounding_radius": 4.4, "v_max": 11.1, "phi_max_deg": 33.3, "color": [0.7, 0.1, 0.1]},
    "car": {"v_max": 12.0, "a_max": 2.25},
    "walker": {"motion": "pedestrian", "shape": {"circles": [[0, 0, 0.3]]}, "width": 0.6,
               "body_x_min": -0.3, "body_x_max": 0.3, "bounding_radius": 0.3, "v_max": 1.9,
               "a_max": 1.5, "b_max": 1.5, "type_code": 1, "color": [0.1, 0.9, 0.3]}
  },
  "agents": [
    {"id": 7, "type": "car", "position": [0, 0], "heading_deg": 33.3, "speed": 4.2,
     "goal": [30, 0], "goal_tolerance": 1.5, "preferred_speed": 6.0,
     "overrides": {"v_max": 9.0, "color": [1, 0, 0]}},
    {"type": "bus", "position": [0, 10], "heading_deg": -90, "goal": [0, -10]},
    {"type": "pedestrian", "position": [-5, -5], "heading_deg": 181.7, "goal": [-5, 5]},
    {"id": 0, "type": "walker", "position": [20, -10], "goal": [20, 10]},
    {"type": "bicycle", "position": [25, 5], "goal": [-25, 5], "overrides": {}}
  ],
  "method": "orca",
  "params": {"metrics.collision_depth": 0.05, "world.neighbour_cell": 7.5}
})";

}  // namespace

TEST_CASE("built-in types carry the spec's values") {
  const std::vector<AgentType> types = builtinTypes();
  REQUIRE(types.size() == 5);
  const AgentType* car = findType(types, "car");
  const AgentType* tricycle = findType(types, "tricycle");
  const AgentType* bicycle = findType(types, "bicycle");
  const AgentType* pedestrian = findType(types, "pedestrian");
  const AgentType* golf = findType(types, "golf_cart");
  REQUIRE(car);
  REQUIRE(tricycle);
  REQUIRE(bicycle);
  REQUIRE(pedestrian);
  REQUIRE(golf);

  CHECK(car->shape.circles.size() == 6);
  CHECK(car->shape.edges.size() == 5);
  CHECK(car->wheelbase == 2.7);
  CHECK(car->length() == doctest::Approx(4.5));
  CHECK(car->bounding_radius == 2.42);
  CHECK(car->width == 1.8);
  CHECK(car->v_max == 13.9);
  CHECK(car->a_max == 2.5);
  CHECK(car->b_max == 6.0);
  CHECK(car->phi_max == doctest::Approx(0.61).epsilon(0.002));
  CHECK(car->phi_rate_max == doctest::Approx(0.6).epsilon(1e-4));
  CHECK(car->type_code == 4);

  CHECK(tricycle->shape.circles.size() == 3);
  CHECK(tricycle->wheelbase == 1.9);
  CHECK(tricycle->length() == doctest::Approx(2.8));
  CHECK(tricycle->bounding_radius == 1.52);
  CHECK(tricycle->width == 1.2);
  CHECK(tricycle->v_max == 8.3);
  CHECK(tricycle->phi_rate_max == doctest::Approx(0.8).epsilon(1e-4));
  CHECK(tricycle->type_code == 3);

  CHECK(bicycle->shape.circles.size() == 2);
  CHECK(bicycle->wheelbase == 1.05);
  CHECK(bicycle->length() == doctest::Approx(1.75));
  CHECK(bicycle->bounding_radius == 0.93);
  CHECK(bicycle->width == 0.6);
  CHECK(bicycle->v_max == 5.6);
  CHECK(bicycle->phi_max == doctest::Approx(0.79).epsilon(0.01));
  CHECK(bicycle->phi_rate_max == doctest::Approx(1.5).epsilon(1e-4));
  CHECK(bicycle->type_code == 2);

  CHECK(pedestrian->motion == MotionModel::Pedestrian);
  CHECK(pedestrian->shape.circles.size() == 2);
  CHECK(pedestrian->bounding_radius == 0.25);
  CHECK(pedestrian->width == 0.5);
  CHECK(pedestrian->v_max == 2.5);
  CHECK(pedestrian->type_code == 1);
  CHECK(pedestrian->referencePoint() == Vec2{0, 0});

  CHECK(golf->length() == doctest::Approx(2.4));
  CHECK(golf->width == 1.2);
  CHECK(golf->wheelbase == 1.65);
  CHECK(golf->v_max == 6.7);
  CHECK(golf->type_code == 3);

  // Paper colours: pedestrians green, bicycles pink, tricycles yellow, cars blue.
  CHECK(pedestrian->color[1] > pedestrian->color[0]);
  CHECK(pedestrian->color[1] > pedestrian->color[2]);
  CHECK(bicycle->color[0] > bicycle->color[1]);
  CHECK(bicycle->color[2] > bicycle->color[1]);
  CHECK(tricycle->color[0] > tricycle->color[2]);
  CHECK(tricycle->color[1] > tricycle->color[2]);
  CHECK(car->color[2] > car->color[0]);
  CHECK(car->color[2] > car->color[1]);

  for (const AgentType& t : types) {
    INFO(t.name);
    // Each type's CTMAT fits inside its body extents and width, and its bounding disk
    // (about the footprint centre) covers the CTMAT.
    double x_lo = 1e9, x_hi = -1e9, y_hi = 0, reach = 0;
    for (const Circle& c : t.shape.circles) {
      x_lo = std::min(x_lo, c.c.x - c.r);
      x_hi = std::max(x_hi, c.c.x + c.r);
      y_hi = std::max(y_hi, std::fabs(c.c.y) + c.r);
      reach = std::max(reach, norm(c.c - t.footprintCentre()) + c.r);
    }
    CHECK(x_lo == doctest::Approx(t.body_x_min));
    CHECK(x_hi == doctest::Approx(t.body_x_max));
    CHECK(2 * y_hi == doctest::Approx(t.width));
    CHECK(reach <= t.bounding_radius + 1e-9);
  }
}

TEST_CASE("the type directory loads to the same types as the embedded copy") {
  const std::vector<AgentType> from_dir = loadTypesFromDirectory(kSourceDir + "/assets/types");
  const std::vector<AgentType> embedded = builtinTypes();
  REQUIRE(from_dir.size() == embedded.size());
  for (std::size_t i = 0; i < embedded.size(); ++i) checkSameType(from_dir[i], embedded[i]);
  CHECK_THROWS_AS(loadTypesFromDirectory(kSourceDir + "/no/such/dir"), InputErrors);
}

TEST_CASE("a minimal scene gets the documented defaults") {
  const Scene s = parseOk(R"({"schema_version": 1})");
  CHECK(s.name.empty());
  CHECK(s.seed == 1);
  CHECK(s.dt == 1.0 / 30.0);
  CHECK(s.control_interval == 0.1);
  CHECK(s.duration == 30.0);
  CHECK(s.bounds_min == Vec2{-50, -50});
  CHECK(s.bounds_max == Vec2{50, 50});
  CHECK(s.method == "autorvo");
  CHECK(s.agents.empty());
  CHECK(s.obstacles.empty());
  CHECK(s.params == ParamSet::defaults());
  CHECK(s.types.size() == builtinTypes().size());

  const Scene a = parseOk(R"({"schema_version": 1,
      "agents": [{"position": [1, 2], "goal": [3, 4]}]})");
  REQUIRE(a.agents.size() == 1);
  CHECK(a.agents[0].id == 0);
  CHECK(a.agents[0].type == "car");
  CHECK(a.agents[0].heading == 0.0);
  CHECK(a.agents[0].speed == 0.0);
  CHECK(a.agents[0].steer == 0.0);
  CHECK(a.agents[0].goal_tolerance == 1.0);
  CHECK(a.agents[0].preferred_speed == 0.0);
}

TEST_CASE("scene types override built-in fields and define new types from a base") {
  const Scene s = parseOk(kRichScene);
  const AgentType* car = findType(s.types, "car");
  const std::vector<AgentType> builtins = builtinTypes();
  const AgentType* builtin_car = findType(builtins, "car");
  REQUIRE(car);
  REQUIRE(builtin_car);
  CHECK(car->v_max == 12.0);
  CHECK(car->a_max == 2.25);
  CHECK(car->b_max == builtin_car->b_max);  // untouched fields keep the built-in value
  CHECK(car->wheelbase == builtin_car->wheelbase);

  const AgentType* bus = findType(s.types, "bus");
  REQUIRE(bus);
  CHECK(bus->motion == MotionModel::Car);
  CHECK(bus->wheelbase == 6.0);
  CHECK(bus->width == 2.5);
  CHECK(bus->shape.circles.size() == 2);
  CHECK(bus->phi_max == doctest::Approx(degToRad(33.3)));
  CHECK(bus->a_max == 2.25);  // inherited from the scene's car, not the built-in one
  CHECK(bus->type_code == builtin_car->type_code);

  const AgentType* walker = findType(s.types, "walker");
  REQUIRE(walker);
  CHECK(walker->motion == MotionModel::Pedestrian);
  CHECK(walker->wheelbase == 0.0);

  // New types come after the base types, in file order.
  REQUIRE(s.types.size() >= builtinTypes().size() + 2);
  CHECK(s.types[builtinTypes().size()].name == "bus");
  CHECK(s.types[builtinTypes().size() + 1].name == "walker");
}

TEST_CASE("agent overrides give the agent its own derived type") {
  const Scene s = parseOk(kRichScene);
  REQUIRE(s.agents.size() == 5);
  CHECK(s.agents[0].id == 7);
  CHECK(s.agents[0].type == "car#7");
  const AgentType* own = findType(s.types, "car#7");
  REQUIRE(own);
  CHECK(own->v_max == 9.0);
  CHECK(own->a_max == 2.25);  // from the scene's car
  CHECK(own->color == std::array<float, 3>{1.0f, 0.0f, 0.0f});
  CHECK(findType(s.types, "car")->v_max == 12.0);  // the shared type is unchanged

  // Ids: explicit 7 and 0 stay, the others take the smallest free ids in order.
  CHECK(s.agents[1].id == 1);
  CHECK(s.agents[2].id == 2);
  CHECK(s.agents[3].id == 0);
  CHECK(s.agents[4].id == 3);
  CHECK(s.agents[4].type == "bicycle#3");  // empty overrides still make an own type
  CHECK(s.agents[1].type == "bus");
  CHECK(s.agents[0].heading == doctest::Approx(degToRad(33.3)));
}

TEST_CASE("sceneToJson round-trips exactly") {
  registerAll();
  const Scene s = parseOk(kRichScene, "rich.json");
  const std::string text = sceneToJson(s);
  const Scene back = parseOk(text, "rich-written.json");
  checkSameScene(s, back);
  CHECK(sceneToJson(back) == text);
  // Angles are written in degrees, with short values where the source had them.
  CHECK(text.find("\"heading_deg\": 33.3") != std::string::npos);
  CHECK(text.find("\"heading_deg\": -90") != std::string::npos);
  CHECK(text.find("\"phi_max_deg\": 33.3") != std::string::npos);
  CHECK(text.find("\"v_max\": 12") != std::string::npos);

  // A default scene round-trips too, and writes no type or param sections.
  const Scene d = parseOk(R"({"schema_version": 1, "agents": [
      {"type": "pedestrian", "position": [0, 0], "heading_deg": 12.34567, "goal": [1, 1]}]})");
  const std::string dtext = sceneToJson(d);
  CHECK(dtext.find("\"types\"") == std::string::npos);
  CHECK(dtext.find("\"params\"") == std::string::npos);
  checkSameScene(d, parseOk(dtext));
}

TEST_CASE("scenes built in code round-trip through text") {
  Scene s;
  s.types = builtinTypes();
  s.params = ParamSet::defaults();
  s.name = "coded";
  s.seed = 42;
  for (int i = 0; i < 20; ++i) {
    AgentDef a;
    a.id = i;
    a.type = i % 2 ? "car" : "pedestrian";
    a.position = {-40.0 + 4.1 * i, 0.1 * i};
    a.heading = 0.1 * i - 1.0;  // radians with no short degree form
    a.goal = {40.0 - 3.0 * i, 1.0};
    a.speed = 0.7;
    s.agents.push_back(a);
  }
  const Scene back = parseOk(sceneToJson(s));
  checkSameScene(s, back, 1e-15);
  // From then on the text is a fixed point.
  checkSameScene(back, parseOk(sceneToJson(back)));
}

TEST_CASE("syntax errors report line and column") {
  const auto errors = parseErrors("{\n  \"schema_version\": 1,\n  \"dt\" 0.1\n}\n", "syntax.json");
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].pointer.empty());
  CHECK(errors[0].line == 3);
  CHECK(errors[0].column == 10);  // the last character read: the end of the token "0.1"
  CHECK(errors[0].format().rfind("syntax.json:3:10: ", 0) == 0);
  CHECK(errors[0].message.find("expected ':'") != std::string::npos);

  const auto eof = parseErrors("{\"schema_version\": 1,", "eof.json");
  REQUIRE(eof.size() == 1);
  CHECK(eof[0].line == 1);

  // nlohmann reports number overflow without a position; the loader finds the token.
  const auto big = parseErrors("{\"schema_version\": 1,\n \"dt\": 1e400}", "big.json");
  REQUIRE(big.size() == 1);
  CHECK(big[0].line == 2);
  CHECK(big[0].column == 8);
  CHECK(big[0].message.find("1e400") != std::string::npos);
}

TEST_CASE("a walker's a_turn_max: 0 (a_max) unless set, overridable per agent, >= 0") {
  const Scene s = parseOk(R"({"schema_version": 1, "agents": [
      {"type": "pedestrian", "position": [0, 0], "goal": [1, 1]},
      {"type": "pedestrian", "position": [0, 3], "goal": [1, 1], "overrides": {"a_turn_max": 4}}]})");
  const AgentType* walker = findType(s.types, "pedestrian");
  CHECK(walker->a_turn_max == 0.0);
  CHECK(walker->turnAccel() == walker->a_max);
  const AgentType* own = findType(s.types, s.agents[1].type);
  REQUIRE(own);
  CHECK(own->turnAccel() == 4.0);
  const Scene back = parseOk(sceneToJson(s), "written.json");
  CHECK(findType(back.types, back.agents[1].type)->a_turn_max == 4.0);
  const auto errors = parseErrors(R"({"schema_version": 1, "agents": [
      {"type": "pedestrian", "position": [0, 0], "goal": [1, 1], "overrides": {"a_turn_max": -1}}]})");
  INFO(listErrors(errors));
  CHECK(hasPointer(errors, "/agents/0/overrides/a_turn_max", ">= 0"));
}

TEST_CASE("duplicate keys are reported with their pointer") {
  const auto errors = parseErrors(R"({"schema_version": 1, "agents": [
      {"position": [0, 0], "goal": [1, 1]},
      {"position": [0, 3], "goal": [1, 1], "goal": [2, 2]}],
    "bounds": {"min": [-5, -5], "max": [5, 5], "min": [-6, -6]}})");
  INFO(listErrors(errors));
  CHECK(errors.size() == 2);
  CHECK(hasPointer(errors, "/agents/1/goal", "duplicate key"));
  CHECK(hasPointer(errors, "/bounds/min", "duplicate key"));
}

TEST_CASE("all errors are reported in one pass") {
  const auto errors = parseErrors(R"({
    "schema_version": 1,
    "dt": -0.1,
    "duration": 0,
    "bounds": {"min": [0, 0], "max": [10, 10]},
    "obstacles": [{"polygon": [[1, 1], [2, 2]]}],
    "agents": [
      {"id": 1, "type": "cra", "position": [1, 1], "goal": [2, 2]},
      {"id": 1, "type": "car", "position": [50, 1], "goal": [2, 2], "sped": 1}
    ],
    "params": {"metrics.collision_depht": 0.1}
  })",
                                  "multi.json");
  INFO(listErrors(errors));
  CHECK(errors.size() >= 8);
  CHECK(hasPointer(errors, "/dt", "> 0"));
  CHECK(hasPointer(errors, "/duration"));
  CHECK(hasPointer(errors, "/obstacles/0/polygon", "at least 3"));
  CHECK(hasPointer(errors, "/agents/0/type", "did you mean 'car'"));
  CHECK(hasPointer(errors, "/agents/1/id", "duplicate"));
  CHECK(hasPointer(errors, "/agents/1/position", "outside the bounds"));
  CHECK(hasPointer(errors, "/agents/1/sped", "did you mean 'speed'"));
  CHECK(hasPointer(errors, "/params/metrics.collision_depht", "metrics.collision_depth"));
  for (const InputError& e : errors) CHECK(e.file == "multi.json");
}

TEST_CASE("malformed scene corpus: each file fails with the expected error") {
  registerAll();
  const std::string dir = kSourceDir + "/tests/data/bad_scenes/";
  std::ifstream manifest(dir + "expected.txt");
  REQUIRE(manifest.good());
  std::string line;
  int cases = 0;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string file, expected, message;
    in >> file >> expected;
    std::getline(in >> std::ws, message);
    REQUIRE_MESSAGE(!expected.empty(), "manifest line without expectation: " << line);
    ++cases;
    std::vector<InputError> errors;
    try {
      loadScene(dir + file, builtinTypes());
    } catch (const InputErrors& e) {
      errors = e.errors();
    }
    INFO(file << " expects " << expected << " " << message << "\n" << listErrors(errors));
    CHECK_MESSAGE(!errors.empty(), file << " loaded without errors");
    bool found = false;
    for (const InputError& e : errors) {
      const bool where = expected[0] == '/' ? e.pointer == expected
                                            : e.format().find(expected) != std::string::npos;
      if (where && e.message.find(message) != std::string::npos) found = true;
    }
    CHECK_MESSAGE(found, file);
  }
  CHECK(cases >= 25);
}

TEST_CASE("absurd counts are rejected without parsing every element") {
  std::string text = R"({"schema_version": 1, "agents": [)";
  for (int i = 0; i < 100001; ++i) text += i ? ",{}" : "{}";
  text += "]}";
  const auto errors = parseErrors(text);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0].pointer == "/agents");
  CHECK(errors[0].message.find("100000") != std::string::npos);
}

TEST_CASE("agents may not overlap each other or obstacles at the start") {
  // Two cars 4 m apart along x overlap (length 4.5); 5 m apart they are clear.
  const auto errors = parseErrors(R"({"schema_version": 1, "agents": [
      {"position": [0, 0], "goal": [10, 0]},
      {"position": [4, 0], "goal": [10, 5]},
      {"position": [9, 0], "goal": [10, 5]},
      {"type": "pedestrian", "position": [-20, 0], "goal": [10, 5]}],
    "obstacles": [{"polygon": [[-21, -1], [-19, -1], [-19, 1], [-21, 1]]}]})");
  INFO(listErrors(errors));
  CHECK(errors.size() == 2);
  CHECK(hasPointer(errors, "/agents/1/position", "overlaps agent 0"));
  CHECK(hasPointer(errors, "/agents/3/position", "/obstacles/0"));

  // Rotated agents use their rotated shapes: side by side 2 m apart, both heading north.
  parseOk(R"({"schema_version": 1, "agents": [
      {"position": [0, 0], "heading_deg": 90, "goal": [0, 10]},
      {"position": [2, 0], "heading_deg": 90, "goal": [2, 10]}]})");
}

TEST_CASE("obstacle polygons: self-intersecting, zero-area and repeated vertices each named") {
  const auto errors = parseErrors(R"({"schema_version": 1, "bounds": {"min": [-50, -50], "max": [50, 50]},
    "agents": [{"position": [-40, -40], "goal": [-40, 40]}],
    "obstacles": [{"polygon": [[0, 0], [1, 1], [0, 1], [1, 0]]},
                  {"polygon": [[10, 0], [12, 2], [14, 4]]},
                  {"polygon": [[20, 0], [22, 0], [22, 2], [20, 0]]},
                  {"polygon": [[30, 0], [34, 0], [32, 0], [32, 3]]},
                  {"polygon": [[0, 20], [4, 20], [4, 24], [2, 20.5], [0, 24]]},
                  {"polygon": [[0, 30], [4, 30], [2, 30], [4, 34]]}]})");
  INFO(listErrors(errors));
  CHECK(errors.size() == 5);
  // The bow-tie's signed area is zero, but its vertices are not on one line.
  CHECK(hasPointer(errors, "/obstacles/0/polygon", "self-intersecting: edge 0 [0, 0]-[1, 1] meets edge 2"));
  CHECK(hasPointer(errors, "/obstacles/1/polygon", "zero area (all vertices on one line)"));
  CHECK(hasPointer(errors, "/obstacles/2/polygon", "vertex 3 repeats vertex 0 [20, 0]"));
  CHECK(hasPointer(errors, "/obstacles/3/polygon", "edge 0 [30, 0]-[34, 0] folds back onto edge 1"));
  CHECK(hasPointer(errors, "/obstacles/5/polygon", "self-intersecting"));
  // A concave (non-convex) simple polygon is fine.
  for (const InputError& e : errors) CHECK(e.pointer != "/obstacles/4/polygon");
}

TEST_CASE("control_interval must be a whole multiple of dt") {
  parseOk(R"({"schema_version": 1, "dt": 0.1, "control_interval": 0.3})");
  parseOk(R"({"schema_version": 1, "dt": 0.025, "control_interval": 0.1})");
  CHECK(hasPointer(parseErrors(R"({"schema_version": 1, "dt": 0.04, "control_interval": 0.1})"),
                   "/control_interval", "whole multiple"));
  CHECK(hasPointer(parseErrors(R"({"schema_version": 1, "dt": 0.2, "control_interval": 0.1})"),
                   "/control_interval", "whole multiple"));
}

TEST_CASE("scene params overlay the defaults and accept each JSON kind") {
  registerAll();
  const Scene s = parseOk(R"({"schema_version": 1, "params": {"world.neighbour_cell": 8,
      "metrics.gridlock_time": 2.5}})");
  CHECK(s.params.get("world.neighbour_cell") == 8.0);
  CHECK(s.params.get("metrics.gridlock_time") == 2.5);
  CHECK(s.params.get("metrics.collision_depth") == ParamSet::defaults().get("metrics.collision_depth"));
  const auto errors = parseErrors(R"({"schema_version": 1, "params": {
      "world.neighbour_cell": 1000, "metrics.gridlock_time": "5", "metrics.collision_depth": null}})");
  CHECK(hasPointer(errors, "/params/world.neighbour_cell", "[0.5, 100]"));
  CHECK(hasPointer(errors, "/params/metrics.gridlock_time", "expected a number"));
  CHECK(hasPointer(errors, "/params/metrics.collision_depth", "null"));
}

TEST_CASE("loadScene names unreadable files") {
  const std::string path = kSourceDir + "/tests/data/no_such_scene.json";
  try {
    loadScene(path, builtinTypes());
    FAIL("loadScene should throw");
  } catch (const InputErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].file == path);
    CHECK(std::string(e.what()).find("No such file") != std::string::npos);
  }
}

TEST_CASE("InputError::format puts file, location and message together") {
  InputError e;
  e.file = "scenes/x.json";
  e.pointer = "/agents/3/type";
  e.message = "unknown type 'cra' (did you mean 'car'?)";
  CHECK(e.format() == "scenes/x.json:/agents/3/type: unknown type 'cra' (did you mean 'car'?)");
  e.pointer.clear();
  e.line = 4;
  e.column = 7;
  CHECK(e.format() == "scenes/x.json:4:7: unknown type 'cra' (did you mean 'car'?)");
  InputErrors all({e, e});
  CHECK(all.errors().size() == 2);
  CHECK(std::string(all.what()).find('\n') != std::string::npos);
}

TEST_CASE("makeWorld builds the scene's agents, types and obstacles") {
  const Scene s = parseOk(kRichScene);
  const World w = makeWorld(s, 2);
  CHECK(w.config().dt == s.dt);
  CHECK(w.config().control_interval == s.control_interval);
  CHECK(w.config().seed == s.seed);
  CHECK(w.config().bounds_min == s.bounds_min);
  CHECK(w.config().threads == 2);
  CHECK(w.obstacles().size() == 2);
  REQUIRE(w.agents().size() == s.agents.size());
  const Agent* a7 = w.find(7);
  REQUIRE(a7);
  CHECK(w.types()[a7->type_index].name == "car#7");
  CHECK(w.types()[a7->type_index].v_max == 9.0);
  CHECK(w.typeIndex("bus") >= 0);
  CHECK(w.params().get("world.neighbour_cell") == 7.5);
}

TEST_CASE("a scene can start a vehicle backing with its wheels turned (steer_deg, speed < 0)") {
  const Scene s = parseOk(R"({"schema_version": 1, "agents": [
      {"id": 0, "type": "car", "position": [0, 0], "heading_deg": 90, "speed": -1.5,
       "steer_deg": -20, "goal": [0, 20]},
      {"id": 1, "type": "pedestrian", "position": [10, 0], "speed": 1, "goal": [10, 20]}]})");
  REQUIRE(s.agents.size() == 2);
  CHECK(s.agents[0].speed == -1.5);
  CHECK(s.agents[0].steer == doctest::Approx(-20.0 * kPi / 180.0));
  const World w = makeWorld(s, 1);
  const Agent* car = w.find(0);
  REQUIRE(car);
  CHECK(car->state.v == -1.5);
  CHECK(car->state.phi == s.agents[0].steer);
  CHECK(w.find(1)->state.phi == 0.0);
  // Written back only where it is set, and read back to the same bits.
  const std::string text = sceneToJson(s);
  CHECK(text.find("\"steer_deg\": -20") != std::string::npos);
  CHECK(text.find("steer_deg", text.find("\"pedestrian\"")) == std::string::npos);
  const Scene back = parseOk(text);
  CHECK(back.agents[0].steer == s.agents[0].steer);
  CHECK(back.agents[0].speed == s.agents[0].speed);
}

TEST_CASE("the scenes shipped in scenes/ load") {
  registerAll();
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSourceDir + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    INFO(entry.path().string());
    try {
      loadScene(entry.path().string(), builtinTypes());
    } catch (const InputErrors& e) {
      FAIL_CHECK(std::string(e.what()));
    }
  }
  MESSAGE(count << " scenes checked");
}

TEST_CASE("docs/scene.schema.json is the generated schema") {
  registerAll();
  // Other cases of this binary register test-only entries (test.*, fields.*) in the process-wide
  // table, and the schema lists every entry: compare only in a process without them (ctest runs
  // every case in its own process, so CI always compares).
  for (const ParamSpec& spec : ParamTable::instance().all()) {
    if (spec.name.rfind("test.", 0) == 0 || spec.name.rfind("fields.", 0) == 0) {
      MESSAGE("skipped: test-only parameters are registered in this process (" << spec.name << ")");
      return;
    }
  }
  const std::string schema = sceneJsonSchema();
  const std::string path = kSourceDir + "/docs/scene.schema.json";
  if (const char* update = std::getenv("AUTORVO_UPDATE_SCHEMA"); update && *update == '1') {
    writeFileAtomic(path, schema);
    MESSAGE("rewrote " << path);
  }
  std::string committed;
  try {
    committed = readFile(path);
  } catch (const std::exception&) {
  }
  const bool up_to_date = committed == schema;
  CHECK_MESSAGE(up_to_date,
                path << " is out of date with the field lists / parameter table. Refresh it with:\n"
                     << "  AUTORVO_UPDATE_SCHEMA=1 <build>/bin/test_engine "
                        "-tc=\"docs/scene.schema.json is the generated schema\"");
  // Spot checks that the schema carries the table's ranges.
  CHECK(schema.find("\"metrics.collision_depth\"") != std::string::npos);
  CHECK(schema.find("\"https://json-schema.org/draft/2020-12/schema\"") != std::string::npos);
  CHECK(schema.find("\"phi_max_deg\"") != std::string::npos);
}
