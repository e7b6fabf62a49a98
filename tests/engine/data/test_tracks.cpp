// Tracks: smoothed finite differences, heading hold, type scaling, the meta sidecar, and cutting
// a window of tracks into a scene (tests/data/import/tracks/window.csv).
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/scene.hpp"
#include "engine/data/tracks.hpp"

using namespace arvo;

namespace {

const std::string kFixtures = AUTORVO_SOURCE_DIR "/tests/data/import";

Track makeTrack(AgentId id, const std::string& type,
                const std::vector<std::pair<std::int64_t, Vec2>>& samples, double fps) {
  Track t;
  t.id = id;
  t.type = type;
  for (const auto& [frame, p] : samples)
    t.samples.push_back({frame, static_cast<double>(frame) / fps, p, 0.0, 0.0});
  return t;
}

struct WindowFixture {
  std::vector<Track> tracks;
  TracksMeta meta;
  WindowFixture() {
    const std::string csv = kFixtures + "/tracks/window.csv";
    tracks = groupTracks(loadTrajectoryCsv(csv), csv);
    meta = loadTracksMeta(tracksMetaPath(csv));
  }
};

AgentType builtinType(const std::string& name) {
  for (const AgentType& t : builtinTypes())
    if (t.name == name) return t;
  throw std::logic_error("no built-in type " + name);
}

WindowOptions windowOptions() {
  WindowOptions o;
  o.start = 0;
  o.frames = 10;
  o.goal_after = 20;
  o.margin = 2.0;
  return o;
}

const WindowAgent* findAgent(const std::vector<WindowAgent>& list, AgentId id) {
  for (const WindowAgent& a : list)
    if (a.def.id == id) return &a;
  return nullptr;
}

const AgentDef* sceneAgent(const Scene& s, AgentId id) {
  for (const AgentDef& a : s.agents)
    if (a.id == id) return &a;
  return nullptr;
}

const AgentType* sceneType(const Scene& s, const std::string& name) {
  for (const AgentType& t : s.types)
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace

TEST_CASE("smoothedVelocities: exact on linear motion, gaps split runs, single samples have none") {
  std::vector<std::pair<std::int64_t, Vec2>> s;
  for (int f = 0; f < 10; ++f) s.push_back({f, {0.1 * f, 0.0}});               // 1 m/s along +x
  for (int f = 20; f < 23; ++f) s.push_back({f, {5.0, -0.2 * (f - 20)}});      // 2 m/s along -y
  s.push_back({30, {9.0, 9.0}});                                               // alone
  const Track t = makeTrack(1, "pedestrian", s, 10.0);
  CHECK(t.runEnd(0) == 9);
  CHECK(t.runEnd(10) == 12);
  CHECK(t.runEnd(13) == 13);
  const std::vector<Vec2> v = smoothedVelocities(t, 10.0, 3);
  for (int i = 0; i < 10; ++i) {  // one-sided at the run ends, still exact for a line
    CHECK(v[i].x == doctest::Approx(1.0));
    CHECK(v[i].y == doctest::Approx(0.0));
  }
  for (int i = 10; i < 13; ++i) {  // the jump across the gap never enters the estimate
    CHECK(v[i].x == doctest::Approx(0.0));
    CHECK(v[i].y == doctest::Approx(-2.0));
  }
  CHECK(v[13].x == 0.0);
  CHECK(v[13].y == 0.0);
}

TEST_CASE("smoothedVelocities: the window averages out jitter that a plain difference keeps") {
  std::vector<std::pair<std::int64_t, Vec2>> s;
  for (int f = 0; f < 40; ++f) s.push_back({f, {0.1 * f + 0.03 * std::sin(2.1 * f), 0.0}});
  const Track t = makeTrack(1, "pedestrian", s, 10.0);
  const std::vector<Vec2> plain = smoothedVelocities(t, 10.0, 1);
  const std::vector<Vec2> smooth = smoothedVelocities(t, 10.0, 6);
  double plain_err = 0.0, smooth_err = 0.0;
  for (int i = 6; i < 34; ++i) {
    plain_err = std::max(plain_err, std::fabs(plain[i].x - 1.0));
    smooth_err = std::max(smooth_err, std::fabs(smooth[i].x - 1.0));
  }
  CHECK(plain_err > 0.1);
  CHECK(smooth_err < 0.05);
}

TEST_CASE("headingsFromVelocities: slow samples keep the previous heading") {
  std::vector<double> h, sp;
  headingsFromVelocities({{0.01, 0.0}, {0.0, 1.0}, {0.05, 0.05}, {-1.0, 0.0}}, 0.1, h, sp);
  CHECK(h[0] == doctest::Approx(kPi / 2));  // before the first fast sample: its heading
  CHECK(h[1] == doctest::Approx(kPi / 2));
  CHECK(h[2] == doctest::Approx(kPi / 2));  // slow: held
  CHECK(h[3] == doctest::Approx(kPi));
  CHECK(sp[2] == doctest::Approx(std::hypot(0.05, 0.05)));
  headingsFromVelocities({{0.01, 0.0}, {0.0, 0.02}}, 0.1, h, sp);
  CHECK(h[0] == 0.0);
  CHECK(h[1] == 0.0);
}

TEST_CASE("scaledType: a measured size keeps the shape inside the length x width box") {
  const std::vector<AgentType> types = builtinTypes();
  for (const AgentType& base : types) {
    for (const auto& [length, width] : {std::pair<double, double>{3.9, 1.3}, {2.2, 1.2}, {12.0, 2.5},
                                        {0.5 * base.length(), 0.5 * base.width}}) {
      INFO(base.name << " -> " << length << " x " << width);
      const AgentType t = scaledType(base, length, width);
      CHECK(t.name == base.name);
      CHECK(t.length() == doctest::Approx(length));
      CHECK(t.width == doctest::Approx(width));
      CHECK(t.wheelbase == doctest::Approx(base.wheelbase * length / base.length()));
      for (const Circle& c : t.shape.circles) {
        CHECK(c.c.x - c.r >= t.body_x_min - 1e-9);
        CHECK(c.c.x + c.r <= t.body_x_max + 1e-9);
        CHECK(std::fabs(c.c.y) + c.r <= 0.5 * width + 1e-9);
        CHECK(norm(c.c - t.footprintCentre()) + c.r <= t.bounding_radius + 1e-9);
      }
      CHECK(t.bounding_radius >= std::hypot(0.5 * length, 0.5 * width) - 1e-12);
    }
  }
  // Uniform scaling is exact: the pedestrian at half size has half radii.
  for (const AgentType& base : types)
    if (base.name == "pedestrian") {
      const AgentType half = scaledType(base, 0.5 * base.length(), 0.5 * base.width);
      CHECK(half.shape.circles[0].r == doctest::Approx(0.5 * base.shape.circles[0].r));
      CHECK(half.shape.circles[0].c.y == doctest::Approx(0.5 * base.shape.circles[0].c.y));
    }
}

TEST_CASE("tracks meta: round trip, errors carry JSON pointers") {
  TracksMeta m;
  m.dataset = "dut";
  m.clip = "intersection_07";
  m.sources = {"a.csv", "b.csv"};
  m.fps = 23.98;
  m.transform = "y flipped";
  TrackAgentInfo a;
  a.id = 1000;
  a.type = "car";
  a.label = "veh";
  a.source_id = "veh 0";
  a.length = 4.1;
  a.width = 1.5;
  a.size_source = "corners";
  TrackAgentInfo b;
  b.id = 3;
  b.type = "pedestrian";
  m.agents = {b, a};
  const TracksMeta back = parseTracksMeta(tracksMetaToJson(m), "m.json");
  CHECK(back.dataset == "dut");
  CHECK(back.sources.size() == 2);
  CHECK(back.fps == 23.98);
  REQUIRE(back.agents.size() == 2);
  CHECK(back.agents[0].id == 3);  // sorted by id
  REQUIRE(back.find(1000));
  CHECK(back.find(1000)->length == 4.1);
  CHECK(back.find(1000)->size_source == "corners");
  CHECK(back.find(3)->length == 0.0);
  CHECK(back.find(7) == nullptr);
  CHECK(tracksMetaPath("out/x.csv") == "out/x.meta.json");
  CHECK(tracksMetaPath("out/x.tsv") == "out/x.tsv.meta.json");
  CHECK(windowSidecarPath("w/s.json") == "w/s.window.json");

  try {
    loadTracksMeta(kFixtures + "/tracks/bad.meta.json");
    FAIL("expected InputErrors");
  } catch (const InputErrors& e) {
    std::string all;
    for (const InputError& err : e.errors()) all += err.format() + "\n";
    CHECK(all.find("bad.meta.json:/fps: ") != std::string::npos);
    CHECK(all.find("bad.meta.json:/agents/0/id: ") != std::string::npos);
  }
  CHECK_THROWS_AS(parseTracksMeta("{\"format\": ", "x.json"), InputErrors);
  CHECK_THROWS_AS(loadTracksMeta(kFixtures + "/tracks/none.meta.json"), InputErrors);
}

TEST_CASE("groupTracks: a repeated frame or a type change is an input error") {
  std::vector<TrajectoryRow> rows(3);
  rows[0].id = rows[1].id = rows[2].id = 4;
  rows[0].type = rows[1].type = rows[2].type = "car";
  rows[0].frame = 2;
  rows[1].frame = 1;
  rows[2].frame = 2;
  CHECK_THROWS_WITH_AS(groupTracks(rows, "t.csv"), doctest::Contains("two rows for frame 2"), InputErrors);
  rows[2].frame = 3;
  const std::vector<Track> ok = groupTracks(rows, "t.csv");
  REQUIRE(ok.size() == 1);
  CHECK(ok[0].samples.front().frame == 1);  // sorted
  rows[2].type = "pedestrian";
  CHECK_THROWS_WITH_AS(groupTracks(rows, "t.csv"), doctest::Contains("type changes"), InputErrors);
  // Round trip to rows, ordered by frame then id.
  const std::vector<TrajectoryRow> back = tracksToRows(ok);
  CHECK(back.size() == 3);
  CHECK(back[0].frame == 1);
  CHECK(back[2].frame == 3);
}

TEST_CASE("sceneFromTracks: start agents, the paper's goals, entering agents, overlaps, clamping") {
  const WindowFixture fx;
  const WindowOptions o = windowOptions();
  const SceneWindow w = sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv");
  const Scene& s = w.scene;

  CHECK(w.fps == 10.0);
  CHECK(w.last_frame == 9);
  CHECK(s.dt == doctest::Approx(0.1));
  CHECK(s.control_interval == doctest::Approx(0.3));
  CHECK(s.duration == doctest::Approx(0.9));  // 10 frames = 9 steps
  CHECK(s.name == "test-window-f0");

  // Present at frame 0: 1, 2, 4, 5, 6, 7, 8, 9; 6 sits on 1 and is dropped; 3 enters at frame 3.
  CHECK(s.agents.size() == 7);
  CHECK(w.agents.size() == 7);
  CHECK(sceneAgent(s, 3) == nullptr);
  CHECK(sceneAgent(s, 6) == nullptr);
  REQUIRE(w.entering.size() == 1);
  CHECK(w.entering[0].def.id == 3);
  CHECK(w.entering[0].first_frame == 3);
  CHECK(w.entering[0].def.position.x == doctest::Approx(-5.0));
  CHECK(w.entering[0].def.goal.y == doctest::Approx(1.7));  // frame 20 = start + goal_after
  REQUIRE(w.dropped.size() == 1);
  CHECK(w.dropped[0].def.id == 6);
  CHECK(w.dropped[0].note.find("agent 1") != std::string::npos);

  // Goal rule: position goal_after frames after the start ...
  const WindowAgent* a1 = findAgent(w.agents, 1);
  REQUIRE(a1);
  CHECK(a1->goal_frame == 20);
  CHECK_FALSE(a1->goal_at_disappearance);
  CHECK(sceneAgent(s, 1)->goal.x == doctest::Approx(2.0));
  CHECK(sceneAgent(s, 1)->speed == doctest::Approx(1.0));
  CHECK(sceneAgent(s, 1)->heading == doctest::Approx(0.0));
  // ... or where the agent disappears, if earlier.
  const WindowAgent* a2 = findAgent(w.agents, 2);
  REQUIRE(a2);
  CHECK(a2->goal_frame == 8);
  CHECK(a2->goal_at_disappearance);
  CHECK(sceneAgent(s, 2)->goal.y == doctest::Approx(5.0));

  // Measured car size becomes a per-agent type.
  const AgentDef* car = sceneAgent(s, 4);
  REQUIRE(car);
  CHECK(car->type == "car#4");
  const AgentType* car_type = sceneType(s, "car#4");
  REQUIRE(car_type);
  CHECK(car_type->length() == doctest::Approx(3.0));
  CHECK(car_type->width == doctest::Approx(1.4));
  CHECK(findAgent(w.agents, 4)->sized_from_data);
  CHECK(car->goal.x == doctest::Approx(14.0));

  // 0.42 m beside agent 1: shrinks to the largest 0.05 step that clears it (0.25 + 0.25 s < 0.42).
  const WindowAgent* a5 = findAgent(w.agents, 5);
  REQUIRE(a5);
  CHECK(a5->scale == doctest::Approx(0.65));
  CHECK(w.shrunk == 1);
  CHECK(sceneAgent(s, 5)->type == "pedestrian#5");
  CHECK(sceneType(s, "pedestrian#5")->width == doctest::Approx(0.5 * 0.65));

  // Speeds: above v_max and negative are clamped into [0, v_max].
  CHECK(sceneAgent(s, 7)->speed == doctest::Approx(2.5));
  CHECK(findAgent(w.agents, 7)->data_speed == doctest::Approx(3.0));
  CHECK(findAgent(w.agents, 7)->speed_clamped);
  CHECK(sceneAgent(s, 8)->speed == 0.0);
  CHECK(w.clamped == 2);
  // The CSV columns are used as they are by default (agent 9's are deliberately wrong).
  CHECK(sceneAgent(s, 9)->speed == 0.0);
  CHECK(sceneAgent(s, 9)->heading == doctest::Approx(2.0));

  // Bounds: the data extent (all window agents, up to their goals) plus the margin.
  CHECK(s.bounds_min.x == doctest::Approx(-5.0 - 2.0));
  CHECK(s.bounds_max.x == doctest::Approx(20.0 + 2.0));
  CHECK(s.bounds_min.y == doctest::Approx(-6.0 - 2.0));
  CHECK(s.bounds_max.y == doctest::Approx(6.0 + 2.0));

  // The scene survives the writer and the loader.
  const Scene again = parseScene(sceneToJson(s), "again.json", builtinTypes());
  CHECK(again.agents.size() == 7);
}

TEST_CASE("sceneFromTracks: a walker leaving the view carries its goal on; the paper's rule on request") {
  // Walks +x at 1.2 m/s for 1 s (10 fps), then leaves; the goal frame is 20 (1 s later).
  std::vector<std::pair<std::int64_t, Vec2>> walk, stand;
  for (std::int64_t f = 0; f <= 10; ++f) {
    walk.push_back({f, Vec2{0.12 * static_cast<double>(f), 0.0}});
    stand.push_back({f, Vec2{0.0, 5.0}});
  }
  const std::vector<Track> tracks{makeTrack(1, "pedestrian", walk, 10.0),
                                  makeTrack(2, "pedestrian", stand, 10.0)};
  WindowOptions o = windowOptions();
  const SceneWindow w = sceneFromTracks(tracks, nullptr, o, builtinTypes(), "leaving.csv");
  const WindowAgent* a1 = findAgent(w.agents, 1);
  REQUIRE(a1);
  CHECK(a1->goal_at_disappearance);
  CHECK(a1->goal_carried_on);
  CHECK(a1->goal_frame == 10);
  // Last seen at 1.2 m, its last 0.5 s at 1.2 m/s, 1 s before the goal frame.
  CHECK(sceneAgent(w.scene, 1)->goal.x == doctest::Approx(2.4));
  CHECK(sceneAgent(w.scene, 1)->goal.y == doctest::Approx(0.0));
  CHECK(w.scene.bounds_max.x >= 2.4);  // the bounds hold the carried-on goal
  CHECK(sceneAgent(w.scene, 2)->goal.y == doctest::Approx(5.0));  // standing: stays put
  o.goal_carries_on = false;
  const SceneWindow paper = sceneFromTracks(tracks, nullptr, o, builtinTypes(), "leaving.csv");
  CHECK_FALSE(findAgent(paper.agents, 1)->goal_carried_on);
  CHECK(sceneAgent(paper.scene, 1)->goal.x == doctest::Approx(1.2));
  CHECK(carriedGoal({0, 0}, 1.0, {3, 4}, 1.0, 2.0).x == 3.0);  // no time between: last position
}

TEST_CASE("sceneFromTracks: heading and speed from smoothed finite differences on request") {
  const WindowFixture fx;
  WindowOptions o = windowOptions();
  o.velocity_from_positions = true;
  const SceneWindow w = sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv");
  const AgentDef* a9 = sceneAgent(w.scene, 9);
  REQUIRE(a9);
  CHECK(a9->speed == doctest::Approx(1.0));
  CHECK(a9->heading == doctest::Approx(0.0));
  // The parked car has no motion to measure.
  CHECK(sceneAgent(w.scene, 8)->speed == doctest::Approx(0.0));
}

TEST_CASE("sceneFromTracks: goal_after shorter than the window, frame rate without a meta") {
  const WindowFixture fx;
  WindowOptions o = windowOptions();
  o.start = 2;
  o.goal_after = 4;
  const SceneWindow w = sceneFromTracks(fx.tracks, nullptr, o, builtinTypes(), "window.csv");
  CHECK(w.fps == doctest::Approx(10.0));  // inferred from t
  CHECK(w.scene.name == "window-f2");
  const WindowAgent* a1 = findAgent(w.agents, 1);
  REQUIRE(a1);
  CHECK(a1->goal_frame == 6);
  CHECK(sceneAgent(w.scene, 1)->position.x == doctest::Approx(0.2));
  CHECK(sceneAgent(w.scene, 1)->goal.x == doctest::Approx(0.6));
  // Without the meta the car keeps the type's default size.
  CHECK(sceneAgent(w.scene, 4)->type == "car");
  // Agent 3 enters at frame 3, within 2..11; its goal comes 4 frames after the start (frame 6).
  REQUIRE(w.entering.size() == 1);
  CHECK(w.entering[0].goal_frame == 6);
}

TEST_CASE("sceneFromTracks: windows outside the data, bad options and unknown types") {
  const WindowFixture fx;
  WindowOptions o = windowOptions();
  o.start = 25;  // 25..34 but the data end at 30
  CHECK_THROWS_WITH_AS(sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv"),
                       doctest::Contains("outside the data"), std::invalid_argument);
  o = windowOptions();
  o.frames = 1;
  CHECK_THROWS_AS(sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv"),
                  std::invalid_argument);
  o = windowOptions();
  o.min_scale = 0.0;
  CHECK_THROWS_AS(sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv"),
                  std::invalid_argument);
  std::vector<std::pair<std::int64_t, Vec2>> samples;
  for (int f = 0; f < 10; ++f) samples.push_back({f, {0.1 * f, 0.0}});
  std::vector<Track> odd = {makeTrack(1, "unicycle", samples, 10.0)};
  CHECK_THROWS_WITH_AS(sceneFromTracks(odd, nullptr, windowOptions(), builtinTypes(), "odd.csv"),
                       doctest::Contains("unknown type 'unicycle'"), InputErrors);
  // A header-only file is bad input (exit 3 in the CLI) naming the file, even without --fps.
  try {
    sceneFromTracks({}, nullptr, windowOptions(), builtinTypes(), "empty.csv");
    FAIL("no error for an empty tracks file");
  } catch (const InputErrors& e) {
    REQUIRE(e.errors().size() == 1);
    CHECK(e.errors()[0].file == "empty.csv");
    CHECK(e.errors()[0].message.find("no rows") != std::string::npos);
  }
}

TEST_CASE("windowSidecarJson: where the real data are, and every agent's goal rule") {
  const WindowFixture fx;
  const WindowOptions o = windowOptions();
  const SceneWindow w = sceneFromTracks(fx.tracks, &fx.meta, o, builtinTypes(), "window.csv");
  WindowSource src;
  src.tracks_path = "window.csv";
  src.tracks_sha256 = "abc";
  src.meta_path = "window.meta.json";
  src.scene_path = "scene.json";
  const nlohmann::json j = nlohmann::json::parse(windowSidecarJson(w, &fx.meta, o, src));
  CHECK(j["format"] == "autorvo-window");
  CHECK(j["tracks"] == "window.csv");
  CHECK(j["dataset"] == "test");
  CHECK(j["start_frame"] == 0);
  CHECK(j["frames"] == 10);
  CHECK(j["last_frame"] == 9);
  CHECK(j["goal_after"] == 20);
  CHECK(j["goal_carries_on"] == true);
  CHECK(j["fps"] == 10.0);
  CHECK(j["counts"]["agents"] == 7);
  CHECK(j["counts"]["entering"] == 1);
  CHECK(j["counts"]["dropped"] == 1);
  CHECK(j["counts"]["shrunk"] == 1);
  CHECK(j["counts"]["speed_clamped"] == 2);
  REQUIRE(j["entering"].size() == 1);
  CHECK(j["entering"][0]["id"] == 3);
  CHECK(j["entering"][0]["first_frame"] == 3);
  CHECK(j["dropped"][0]["id"] == 6);
  bool saw_disappears = false;
  for (const auto& a : j["agents"])
    if (a["id"] == 2) saw_disappears = a["goal_rule"] == "disappears, carried on" && a["goal_frame"] == 8;
  CHECK(saw_disappears);
}

TEST_CASE("motionHistory: preferred speed from the path before the frame, steering from the yaw rate") {
  const double fps = 10.0;
  const AgentType walker = builtinType("pedestrian");
  // A walker at 1.2 m/s for 3 s: the last 2 s give 1.2 m/s.
  std::vector<std::pair<std::int64_t, Vec2>> walk;
  for (int f = 0; f <= 30; ++f) walk.push_back({f, {1.2 * f / fps, 0.0}});
  const Track t = makeTrack(1, "pedestrian", walk, fps);
  CHECK(motionHistory(t, 30, 2.0, fps, walker).preferred_speed == doctest::Approx(1.2));
  CHECK(motionHistory(t, 30, 2.0, fps, walker).steer == 0.0);  // walkers have no steering
  CHECK(motionHistory(t, 30, 0.0, fps, walker).preferred_speed == 0.0);  // off: the paper
  // At its first sample there is no history: the method's default.
  CHECK(motionHistory(t, 0, 2.0, fps, walker).preferred_speed == 0.0);
  // Standing (jitter of a few mm) leaves the preferred speed to the method.
  std::vector<std::pair<std::int64_t, Vec2>> stand;
  for (int f = 0; f <= 30; ++f) stand.push_back({f, {0.003 * (f % 2), 0.0}});
  CHECK(motionHistory(makeTrack(2, "pedestrian", stand, fps), 30, 2.0, fps, walker).preferred_speed == 0.0);

  // A car on a circle of radius R at v: yaw rate v / R, steering atan(L / R).
  const AgentType car = builtinType("car");
  const double v = 5.0, R = 20.0;
  std::vector<std::pair<std::int64_t, Vec2>> arc;
  for (int f = 0; f <= 30; ++f) {
    const double a = v * f / fps / R;
    arc.push_back({f, {R * std::sin(a), R * (1.0 - std::cos(a))}});
  }
  const MotionHistory h = motionHistory(makeTrack(3, "car", arc, fps), 30, 2.0, fps, car);
  CHECK(h.preferred_speed == doctest::Approx(v).epsilon(0.01));
  CHECK(h.steer == doctest::Approx(std::atan(car.wheelbase / R)).epsilon(0.02));
}

TEST_CASE("sceneFromTracks: the state from history never looks past the window start") {
  const double fps = 10.0;
  std::vector<std::pair<std::int64_t, Vec2>> walk, drive;
  for (int f = 0; f <= 60; ++f) {
    walk.push_back({f, {1.1 * f / fps, 0.0}});
    const double a = 5.0 * f / fps / 25.0;
    drive.push_back({f, {25.0 * std::sin(a), 30.0 + 25.0 * (1.0 - std::cos(a))}});
  }
  std::vector<Track> tracks = {makeTrack(1, "pedestrian", walk, fps), makeTrack(2, "car", drive, fps)};
  for (Track& t : tracks)
    for (std::size_t i = 0; i < t.samples.size(); ++i)
      t.samples[i].speed = i > 0 ? norm(t.samples[i].position - t.samples[i - 1].position) * fps : 0.0;
  WindowOptions o;
  o.start = 30;
  o.frames = 10;
  o.goal_after = 20;
  o.fps = fps;
  const SceneWindow before = sceneFromTracks(tracks, nullptr, o, builtinTypes(), "t.csv");
  REQUIRE(before.scene.agents.size() == 2);
  CHECK(before.scene.agents[0].preferred_speed == doctest::Approx(1.1));
  CHECK(before.scene.agents[1].preferred_speed == doctest::Approx(5.0).epsilon(0.01));
  CHECK(before.scene.agents[1].steer > 0.05);

  // Everything after the start changes (faster, turning the other way): the initial state does not.
  for (Track& t : tracks)
    for (TrackSample& s : t.samples)
      if (s.frame > o.start) {
        s.position = s.position + Vec2{0.5 * static_cast<double>(s.frame - o.start), -0.3 * static_cast<double>(s.frame - o.start)};
        s.speed *= 3.0;
        s.heading += 1.0;
      }
  const SceneWindow after = sceneFromTracks(tracks, nullptr, o, builtinTypes(), "t.csv");
  REQUIRE(after.scene.agents.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const AgentDef &b = before.scene.agents[i], &a = after.scene.agents[i];
    CAPTURE(i);
    CHECK(a.position == b.position);
    CHECK(a.heading == b.heading);
    CHECK(a.speed == b.speed);
    CHECK(a.preferred_speed == b.preferred_speed);
    CHECK(a.steer == b.steer);
    CHECK_FALSE(a.goal == b.goal);  // the paper's goal rule does look ahead (documented)
  }
  o.history_seconds = 0.0;
  const SceneWindow paper = sceneFromTracks(tracks, nullptr, o, builtinTypes(), "t.csv");
  CHECK(paper.scene.agents[0].preferred_speed == 0.0);
  CHECK(paper.scene.agents[1].steer == 0.0);
}
