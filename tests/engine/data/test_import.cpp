// Importers on tiny synthetic fixtures (tests/data/import) with hand-computed metres, and on
// every real file under ../shared/data when it is there.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <unistd.h>

#include "engine/data/import.hpp"
#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"

using namespace arvo;
namespace fs = std::filesystem;

namespace {

const std::string kFixtures = AUTORVO_SOURCE_DIR "/tests/data/import";
const std::string kRealData = AUTORVO_SOURCE_DIR "/../shared/data";
constexpr double kHalfPi = 1.5707963267948966;

const Track& trackOf(const ImportedTracks& t, AgentId id) {
  for (const Track& track : t.tracks)
    if (track.id == id) return track;
  FAIL("no track " << id);
  static Track none;
  return none;
}

const TrackSample& at(const Track& t, std::int64_t frame) {
  const long i = t.indexOf(frame);
  REQUIRE_MESSAGE(i >= 0, "track " << t.id << " has no frame " << frame);
  return t.samples[static_cast<std::size_t>(i)];
}

/// The first formatted error of what `f` throws ("" if it throws none).
std::string firstError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputErrors& e) {
    REQUIRE(!e.errors().empty());
    return e.errors().front().format();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("sdd: pixels to metres with the yaml scale, y flipped, label mapping, 30 fps") {
  const ImportedTracks t = importSdd(kFixtures + "/sdd/deathCircle/video0", {});
  CHECK(t.meta.dataset == "sdd");
  CHECK(t.meta.clip == "deathCircle/video0");
  CHECK(t.meta.fps == 30.0);
  REQUIRE(t.tracks.size() == 6);

  // Biker: box centre (110 + 2f, 210) px * 0.05 m/px, y negated; +0.1 m per frame = 3 m/s along +x.
  const Track& biker = trackOf(t, 0);
  CHECK(biker.type == "bicycle");
  CHECK(at(biker, 0).position.x == doctest::Approx(5.5));
  CHECK(at(biker, 0).position.y == doctest::Approx(-10.5));
  CHECK(at(biker, 3).position.x == doctest::Approx(5.8));
  CHECK(at(biker, 3).t == doctest::Approx(0.1));
  for (const TrackSample& s : biker.samples) {
    CHECK(s.speed == doctest::Approx(3.0));
    CHECK(s.heading == doctest::Approx(0.0));
  }
  // Pedestrian moving down the image (y + 1 px per frame): 1.5 m/s, heading -pi/2 after the flip.
  // Its lost rows (frames 10, 11) are dropped.
  const Track& ped = trackOf(t, 1);
  CHECK(ped.type == "pedestrian");
  CHECK(ped.samples.size() == 10);
  CHECK(ped.samples.back().frame == 9);
  CHECK(at(ped, 0).position.x == doctest::Approx(10.0));
  CHECK(at(ped, 0).position.y == doctest::Approx(-5.0));
  CHECK(at(ped, 5).speed == doctest::Approx(1.5));
  CHECK(at(ped, 5).heading == doctest::Approx(-kHalfPi));
  // Parked cart: no motion, heading 0.
  const Track& cart = trackOf(t, 2);
  CHECK(cart.type == "golf_cart");
  CHECK(at(cart, 2).speed == doctest::Approx(0.0));
  CHECK(at(cart, 2).heading == 0.0);
  CHECK(trackOf(t, 3).type == "pedestrian");  // Skater
  CHECK(trackOf(t, 4).type == "car");
  CHECK(trackOf(t, 5).type == "car");         // Bus
  const TrackAgentInfo* bus = t.meta.find(5);
  REQUIRE(bus);
  CHECK(bus->label == "Bus");
  CHECK(bus->length == kSddBusLength);
  CHECK(bus->width == kSddBusWidth);
  const TrackAgentInfo* biker_info = t.meta.find(0);
  REQUIRE(biker_info);
  CHECK(biker_info->label == "Biker");
  CHECK(biker_info->length == 0.0);  // SDD boxes are not sizes: type default

  ImportOptions scaled;
  scaled.scale = 0.1;
  const ImportedTracks s = importSdd(kFixtures + "/sdd/deathCircle/video0/annotations.txt", scaled);
  CHECK(at(trackOf(s, 0), 0).position.x == doctest::Approx(11.0));
  CHECK(at(trackOf(s, 0), 0).position.y == doctest::Approx(-21.0));
}

TEST_CASE("sdd: annotation jumps are removed, short ones refilled linearly") {
  const ImportedTracks t = importSdd(kFixtures + "/sdd/deathCircle/video1", {});
  const Track& ped = trackOf(t, 0);
  // Frame 10 was 200 px off (10 m in one frame): refilled at x = 110 px * 0.05.
  // Frames 20..22 move 100 px per frame at the end of the track: removed.
  CHECK(ped.samples.size() == 20);
  CHECK(ped.samples.back().frame == 19);
  CHECK(at(ped, 10).position.x == doctest::Approx(5.5));
  for (const TrackSample& s : ped.samples) CHECK(s.speed == doctest::Approx(1.5));
  REQUIRE(!t.notes.empty());
  CHECK(contains(t.notes.front(), "4 sample(s)"));
  CHECK(contains(t.notes.front(), "1 refilled"));
}

TEST_CASE("sdd: malformed files name the file and line") {
  ImportOptions o;
  o.scale = 0.05;
  const std::string bad = kFixtures + "/sdd_bad/";
  std::string e = firstError([&] { importSdd(bad + "columns", o); });
  CHECK(contains(e, "columns/annotations.txt:3: "));
  CHECK(contains(e, "expected 10 space-separated fields"));
  e = firstError([&] { importSdd(bad + "number", o); });
  CHECK(contains(e, "number/annotations.txt:2: "));
  CHECK(contains(e, "'ymin'"));
  CHECK(contains(e, "'abc'"));
  e = firstError([&] { importSdd(bad + "label", o); });
  CHECK(contains(e, "label/annotations.txt:4: "));
  CHECK(contains(e, "unknown label 'Unicorn'"));
  e = firstError([&] { importSdd(bad + "flag", o); });
  CHECK(contains(e, "flag/annotations.txt:1: "));
  CHECK(contains(e, "'lost': expected 0 or 1"));
  e = firstError([&] { importSdd(bad + "yaml/scene/clip", {}); });
  CHECK(contains(e, "yaml/estimated_scales.yaml:3: "));
  CHECK(contains(e, "scale"));
  e = firstError([&] { importSdd(bad + "missing", o); });
  CHECK(contains(e, "sdd_bad/missing: "));
  CHECK(contains(e, "no such file"));
  // A video folder without a scale anywhere.
  e = firstError([&] { importSdd(bad + "columns", {}); });
  CHECK(contains(e, "--scale"));
}

TEST_CASE("citr: metres kept, y flipped, headings negated, cart centre and size, 29.97 fps") {
  const ImportedTracks t = importCitr(kFixtures + "/citr", [] {
    ImportOptions o;
    o.clip = "test_clip";
    return o;
  }());
  CHECK(t.meta.dataset == "citr");
  CHECK(t.meta.clip == "vci_test/test_clip");
  CHECK(t.meta.fps == kCitrFps);
  REQUIRE(t.tracks.size() == 4);
  const Track& p1 = trackOf(t, 1);
  CHECK(p1.type == "pedestrian");
  CHECK(at(p1, 10).position.x == doctest::Approx(1.0));
  CHECK(at(p1, 10).position.y == doctest::Approx(-2.0));
  CHECK(at(p1, 10).t == doctest::Approx(10.0 / 29.97));
  CHECK(at(p1, 10).speed == doctest::Approx(3.0));
  CHECK(at(p1, 10).heading == doctest::Approx(0.0));
  // vy_est = +1.5 (down the image) -> heading -pi/2.
  const Track& p2 = trackOf(t, 2);
  CHECK(at(p2, 12).position.y == doctest::Approx(-5.1));
  CHECK(at(p2, 12).heading == doctest::Approx(-kHalfPi));
  CHECK(at(p2, 12).speed == doctest::Approx(1.5));
  CHECK(at(trackOf(t, 3), 11).speed == 0.0);
  CHECK(at(trackOf(t, 3), 11).heading == 0.0);
  // Cart: id offset, psi = pi/2 -> heading -pi/2; P_c (5, -4) -> footprint centre 0.1 m behind.
  const Track& cart = trackOf(t, 1001);
  CHECK(cart.type == "golf_cart");
  CHECK(at(cart, 10).heading == doctest::Approx(-kHalfPi));
  CHECK(at(cart, 10).position.x == doctest::Approx(5.0));
  CHECK(at(cart, 10).position.y == doctest::Approx(-3.9));
  CHECK(at(cart, 10).speed == doctest::Approx(2.0));
  const TrackAgentInfo* info = t.meta.find(1001);
  REQUIRE(info);
  CHECK(info->source_id == "veh 1");
  CHECK(info->length == kCitrCartLength);
  CHECK(info->width == kCitrCartWidth);

  // The same clip from one of its files.
  const ImportedTracks f = importCitr(
      kFixtures + "/citr/trajectories_filtered/vci_test/test_clip_traj_veh_filtered.csv", {});
  CHECK(f.tracks.size() == 4);
  // A folder without --clip lists the clips it found.
  const std::string e = firstError([&] { importCitr(kFixtures + "/citr", {}); });
  CHECK(contains(e, "--clip"));
  CHECK(contains(e, "vci_test/test_clip"));
}

TEST_CASE("citr: malformed files name the file and line") {
  const std::string bad = kFixtures + "/citr_bad/";
  std::string e = firstError([&] { importCitr(bad + "columns/c_traj_ped_filtered.csv", {}); });
  CHECK(contains(e, "c_traj_ped_filtered.csv:3: "));
  CHECK(contains(e, "expected 7 columns, found 6"));
  e = firstError([&] { importCitr(bad + "number/c_traj_ped_filtered.csv", {}); });
  CHECK(contains(e, "c_traj_ped_filtered.csv:4: "));
  CHECK(contains(e, "'y_est'"));
  e = firstError([&] { importCitr(bad + "label/c_traj_ped_filtered.csv", {}); });
  CHECK(contains(e, "c_traj_ped_filtered.csv:2: "));
  CHECK(contains(e, "expected 'ped', got 'bike'"));
  e = firstError([&] { importCitr(bad + "header/c_traj_veh_filtered.csv", {}); });
  CHECK(contains(e, "c_traj_veh_filtered.csv:1: "));
  CHECK(contains(e, "expected the header"));
  e = firstError([&] { importCitr(bad + "nothing_here", {}); });
  CHECK(contains(e, "no such file or folder"));
}

TEST_CASE("dut: filtered metres, car sizes from raw corners, separate id spaces, 23.98 fps") {
  ImportOptions o;
  o.clip = "clip_a";
  const ImportedTracks t = importDut(kFixtures + "/dut", o);
  CHECK(t.meta.dataset == "dut");
  CHECK(t.meta.fps == kDutFps);
  REQUIRE(t.tracks.size() == 3);
  const Track& ped = trackOf(t, 0);
  CHECK(ped.type == "pedestrian");
  CHECK(at(ped, 1).position.x == doctest::Approx(5.0));
  CHECK(at(ped, 1).position.y == doctest::Approx(-10.0));
  CHECK(at(ped, 1).t == doctest::Approx(1.0 / 23.98));
  CHECK(at(ped, 1).heading == doctest::Approx(-kHalfPi));
  CHECK(at(ped, 1).speed == doctest::Approx(0.05 * 23.98));
  // Vehicle ids are counted separately in DUT: veh 0 -> 1000, not pedestrian 0.
  const Track& car = trackOf(t, 1000);
  CHECK(car.type == "car");
  CHECK(at(car, 1).position.x == doctest::Approx(20.0));
  CHECK(at(car, 1).position.y == doctest::Approx(-5.0));
  CHECK(at(car, 1).heading == doctest::Approx(0.0));
  CHECK(at(car, 1).speed == doctest::Approx(0.1 * 23.98));
  // 80 x 30 px of corner marks at 20 px/m.
  const TrackAgentInfo* info = t.meta.find(1000);
  REQUIRE(info);
  CHECK(info->length == doctest::Approx(4.0));
  CHECK(info->width == doctest::Approx(1.5));
  CHECK(info->source_id == "veh 0");
}

TEST_CASE("dut: raw pixel tracks with smoothed finite differences and corner headings") {
  ImportOptions o;
  o.clip = "clip_a";
  o.raw = true;
  const ImportedTracks t = importDut(kFixtures + "/dut", o);
  const Track& ped = trackOf(t, 0);
  CHECK(at(ped, 4).position.x == doctest::Approx(5.0));
  CHECK(at(ped, 4).position.y == doctest::Approx(-203.0 / 20.0));
  CHECK(at(ped, 4).speed == doctest::Approx(0.05 * 23.98));
  CHECK(at(ped, 4).heading == doctest::Approx(-kHalfPi));
  const Track& car = trackOf(t, 1000);
  CHECK(at(car, 3).position.x == doctest::Approx(404.0 / 20.0));
  CHECK(at(car, 3).heading == doctest::Approx(0.0));
  CHECK(at(car, 3).speed == doctest::Approx(0.1 * 23.98));
  CHECK(t.meta.find(1000)->length == doctest::Approx(4.0));
  // A raw file given directly selects the raw tracks.
  const ImportedTracks f = importDut(kFixtures + "/dut/trajectories/clip_a_traj_ped.csv", {});
  CHECK(at(trackOf(f, 0), 4).position.y == doctest::Approx(-203.0 / 20.0));
  CHECK(contains(f.meta.transform, "pixels"));
}

TEST_CASE("dut: malformed files name the file and line") {
  const std::string bad = kFixtures + "/dut_bad/";
  std::string e = firstError([&] { importDut(bad + "trajectories/r_traj_ped.csv", {}); });
  CHECK(contains(e, "r_ratio_pixel2meter.txt:1: "));
  CHECK(contains(e, "'twenty'"));
  e = firstError([&] { importDut(bad + "trajectories_filtered/v_traj_veh_filtered.csv", {}); });
  CHECK(contains(e, "v_traj_veh_filtered.csv:3: "));
  CHECK(contains(e, "expected 'veh', got 'car'"));
  e = firstError([&] { importDut(bad + "trajectories_filtered/w_traj_veh_filtered.csv", {}); });
  CHECK(contains(e, "w_traj_veh.csv:3: "));
  CHECK(contains(e, "expected 13 columns, found 11"));
  e = firstError([&] { importDut(kFixtures + "/dut", {}); });
  CHECK(contains(e, "--clip"));
  CHECK(contains(e, "clip_a"));
  ImportOptions o;
  o.clip = "clip_z";
  e = firstError([&] { importDut(kFixtures + "/dut", o); });
  CHECK(contains(e, "clip 'clip_z'"));
}

TEST_CASE("importers: unknown dataset is a usage error") {
  CHECK_THROWS_AS(importDataset("eth", kFixtures, {}), std::invalid_argument);
}

TEST_CASE("writeImportedTracks: CSV in the simulator's format, ordered by frame and id, meta sidecar") {
  ImportOptions o;
  o.clip = "clip_a";
  const ImportedTracks t = importDut(kFixtures + "/dut", o);
  const fs::path dir = fs::temp_directory_path() / ("autorvo_test_import_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string csv = (dir / "tracks.csv").string();
  writeImportedTracks(t, csv);
  const std::vector<TrajectoryRow> rows = loadTrajectoryCsv(csv);
  CHECK(readFile(csv).rfind(trajectoryCsvHeader(false) + "\n", 0) == 0);
  REQUIRE(rows.size() == 21);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool ordered = rows[i - 1].frame < rows[i].frame ||
                         (rows[i - 1].frame == rows[i].frame && rows[i - 1].id < rows[i].id);
    CHECK(ordered);
  }
  CHECK(rows.front().id == 0);
  CHECK(rows.front().x == at(trackOf(t, 0), 1).position.x);  // %.17g round-trips exactly
  CHECK(rows.front().steer == 0.0);
  const TracksMeta meta = loadTracksMeta(tracksMetaPath(csv));
  CHECK(tracksMetaPath(csv) == (dir / "tracks.meta.json").string());
  CHECK(meta.dataset == "dut");
  CHECK(meta.fps == kDutFps);
  REQUIRE(meta.find(1000));
  CHECK(meta.find(1000)->length == doctest::Approx(4.0));
  fs::remove_all(dir);
}

// Every real file: no error, plausible extents and speeds. Modest runtime: one pass per clip.
TEST_CASE("real data: every clip of ../shared/data imports with plausible values") {
  if (!fs::is_directory(kRealData)) {
    std::printf("skipped: %s not found (the real datasets are not checked in)\n", kRealData.c_str());
    return;
  }
  auto check = [](const ImportedTracks& t, const std::string& what) {
    INFO(what);
    REQUIRE(!t.tracks.empty());
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, vmax = 0, t_error = 0;
    int non_finite = 0;
    for (const Track& track : t.tracks)
      for (const TrackSample& s : track.samples) {
        if (!std::isfinite(s.position.x) || !std::isfinite(s.position.y) || !std::isfinite(s.speed) ||
            !std::isfinite(s.heading))
          ++non_finite;
        x0 = std::min(x0, s.position.x);
        x1 = std::max(x1, s.position.x);
        y0 = std::min(y0, s.position.y);
        y1 = std::max(y1, s.position.y);
        vmax = std::max(vmax, std::fabs(s.speed));
        t_error = std::max(t_error, std::fabs(s.t - static_cast<double>(s.frame) / t.meta.fps));
      }
    CHECK(non_finite == 0);
    CHECK(t_error < 1e-9);
    // Image-aligned origin at the top left: x >= 0 and, after the flip, y <= 0.
    CHECK(x0 > -1.0);
    CHECK(y1 < 1.0);
    CHECK(x1 - x0 > 5.0);
    CHECK(x1 - x0 < 150.0);
    CHECK(y1 - y0 > 5.0);
    CHECK(y1 - y0 < 150.0);
    CHECK(vmax < 20.0);
    for (const TrackAgentInfo& a : t.meta.agents)
      if (a.length > 0) {
        CHECK(a.length > 1.5);
        CHECK(a.length < 13.0);
        CHECK(a.width > 0.9);
        CHECK(a.width < 2.6);
      }
  };
  int clips = 0;
  for (const char* video : {"deathCircle/video2", "deathCircle/video4", "nexus/video4", "gates/video8"}) {
    const ImportedTracks t = importSdd(kRealData + "/sdd/" + video, {});
    check(t, std::string("sdd ") + video);
    ++clips;
  }
  for (const auto& group : fs::directory_iterator(kRealData + "/citr/trajectories_filtered"))
    for (const auto& f : fs::directory_iterator(group.path())) {
      const std::string name = f.path().filename().string();
      if (name.size() < 22 || name.compare(name.size() - 22, 22, "_traj_ped_filtered.csv") != 0) continue;
      const ImportedTracks t = importCitr(f.path().string(), {});
      check(t, "citr " + name);
      CHECK(t.tracks.size() == 9);  // 8 pedestrians and the cart
      ++clips;
    }
  for (const auto& f : fs::directory_iterator(kRealData + "/dut/trajectories_filtered")) {
    const std::string name = f.path().filename().string();
    if (name.size() < 22 || name.compare(name.size() - 22, 22, "_traj_ped_filtered.csv") != 0) continue;
    const ImportedTracks filtered = importDut(f.path().string(), {});
    check(filtered, "dut " + name);
    ImportOptions raw;
    raw.raw = true;
    const ImportedTracks r = importDut(f.path().string(), raw);
    check(r, "dut raw " + name);
    CHECK(r.tracks.size() == filtered.tracks.size());
    int sized = 0;
    for (const TrackAgentInfo& a : filtered.meta.agents) sized += a.length > 0;
    CHECK(sized >= 1);  // every copied DUT clip has at least one car with corner points
    ++clips;
  }
  CHECK(clips == 13);
}
