// Off-screen rendering as a user runs it: `autorvo run --frames`, `autorvo render`, and the PNGs
// themselves (size, content, type colours inside each agent's footprint). Cases that need an
// OSMesa context are skipped, with the reason printed, when `autorvo gl-info` cannot make one.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#ifdef AUTORVO_HAVE_RENDERER
#include <stb_image.h>
#endif

#include "engine/data/gzip.hpp"

namespace fs = std::filesystem;

namespace {

struct RenderCliResult {
  int rc = -1;
  std::string out, err;
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path freshDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() /
               ("autorvo-render-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs `env autorvo args` with stdout/stderr captured.
RenderCliResult autorvo(const std::string& args, const std::string& env = "") {
  static int counter = 0;
  const fs::path dir = freshDir("io" + std::to_string(counter++));
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + std::string(AUTORVO_CLI) +
                          " " + args + " >" + (dir / "out").string() + " 2>" +
                          (dir / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  RenderCliResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readAll(dir / "out");
  r.err = readAll(dir / "err");
  fs::remove_all(dir);
  return r;
}

std::string sceneFile(const std::string& name) {
  return std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name;
}

/// Why frames cannot be rendered here ("" when they can).
std::string noGlReason() {
#ifndef AUTORVO_HAVE_RENDERER
  return "autorvo was built without the renderer (AUTORVO_BUILD_RENDERER=OFF)";
#else
  static const std::string reason = [] {
    const RenderCliResult r = autorvo("gl-info");
    return r.rc == 0 ? std::string() : "no OSMesa context: " + r.err;
  }();
  return reason;
#endif
}

#define SKIP_WITHOUT_GL()                                            \
  do {                                                               \
    const std::string why = noGlReason();                            \
    if (!why.empty()) {                                              \
      MESSAGE("skipped: " << why);                                   \
      return;                                                        \
    }                                                                \
  } while (0)

#ifdef AUTORVO_HAVE_RENDERER
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> rgb;  // 3 bytes per pixel, top row first
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Image loadPng(const fs::path& p) {
  Image img;
  unsigned char* data = stbi_load(p.string().c_str(), &img.width, &img.height, &img.channels, 3);
  REQUIRE_MESSAGE(data != nullptr, "cannot decode " << p.string());
  img.rgb.assign(data, data + static_cast<std::size_t>(img.width) * img.height * 3);
  stbi_image_free(data);
  return img;
}

/// A built-in type's colour from assets/ in 8-bit levels.
std::array<int, 3> assetColour(const std::string& type) {
  const auto j = nlohmann::json::parse(
      readAll(std::string(AUTORVO_SOURCE_DIR) + "/assets/types/" + type + ".json"));
  std::array<int, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::lround(j["color"][k].get<double>() * 255.0));
  return c;
}

int maxChannelDiff(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

/// The renderer's fit of a view rectangle (uniform scale, 8 px margin, centred), y up -> down.
struct Mapping {
  double cx, cy, ppm;
  int w, h;
  std::array<int, 2> pixel(double x, double y) const {
    return {static_cast<int>(std::floor(0.5 * w + (x - cx) * ppm)),
            static_cast<int>(std::floor(0.5 * h - (y - cy) * ppm))};
  }
};
Mapping fitView(double x0, double y0, double x1, double y1, int w, int h) {
  const double ppm = std::min((w - 16.0) / (x1 - x0), (h - 16.0) / (y1 - y0));
  return {0.5 * (x0 + x1), 0.5 * (y0 + y1), ppm, w, h};
}
#endif

const char* kTwoAgentScene = R"({
  "schema_version": 1,
  "name": "render-test",
  "seed": 1,
  "dt": 0.03333333333333333,
  "control_interval": 0.1,
  "duration": 1,
  "bounds": {"min": [-50, -50], "max": [50, 50]},
  "method": "direct",
  "obstacles": [],
  "agents": [
    {"id": 0, "type": "car", "position": [-4, 0], "heading_deg": 0, "speed": 0, "goal": [-4, 30]},
    {"id": 1, "type": "pedestrian", "position": [4, 0], "heading_deg": 0, "speed": 0, "goal": [4, -30]}
  ]
})";

}  // namespace

TEST_CASE("render: a run without --frames never creates a GL context") {
  // AUTORVO_NO_GL=1 makes every OSMesa context creation fail, so a run that succeeds under it
  // created none; the same run asking for frames must fail and say why.
  const fs::path out = freshDir("nogl");
  const RenderCliResult plain = autorvo("run " + sceneFile("head-on.json") +
                                            " --method direct --steps 10 -q --out " +
                                            (out / "plain").string(),
                                        "AUTORVO_NO_GL=1");
  CHECK_MESSAGE(plain.rc == 0, plain.err);
  CHECK(fs::exists(out / "plain" / "trajectories.csv"));
  const RenderCliResult framed = autorvo("run " + sceneFile("head-on.json") +
                                             " --method direct --steps 10 -q --out " +
                                             (out / "framed").string() + " --frames " +
                                             (out / "framed" / "f").string(),
                                         "AUTORVO_NO_GL=1");
  CHECK(framed.rc == 1);
  CHECK(framed.err.find("AUTORVO_NO_GL") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "framed" / "f" / "frame_000000.png"));
  fs::remove_all(out);
}

TEST_CASE("render: bad frame options are usage errors (exit 2) before anything runs") {
  const fs::path out = freshDir("badopts");
  const std::string base = "run " + sceneFile("head-on.json") + " --method direct --steps 5 -q --out " +
                           out.string() + " --frames " + (out / "f").string();
  for (const char* bad : {" --size 10x10", " --size 640", " --view 1,2,3", " --view 0,0,0,5",
                          " --overlay disks,sparkles", " --trails -1"}) {
    const RenderCliResult r = autorvo(base + bad);
    CHECK_MESSAGE(r.rc == 2, bad << ": " << r.err);
    CHECK_MESSAGE(!r.err.empty(), bad);
  }
  CHECK_FALSE(fs::exists(out / "trajectories.csv"));
  fs::remove_all(out);
}

TEST_CASE("render: --video says clearly when ffmpeg is not installed") {
  // PATH without ffmpeg: the message must name ffmpeg whether or not this machine has it.
  const fs::path out = freshDir("noffmpeg");
  const std::string run = "run " + sceneFile("head-on.json") + " --method direct --steps 5 -q --out " +
                          out.string() + " --video " + (out / "v.mp4").string();
  const RenderCliResult only_video = autorvo(run, "PATH=/nonexistent");
  CHECK(only_video.rc == 1);
  CHECK(only_video.err.find("ffmpeg") != std::string::npos);
  CHECK(only_video.err.find("not installed") != std::string::npos);
  SKIP_WITHOUT_GL();
  const RenderCliResult with_frames =
      autorvo(run + " --frames " + (out / "f").string() + " --size 160x120", "PATH=/nonexistent");
  CHECK_MESSAGE(with_frames.rc == 0, with_frames.err);
  CHECK(with_frames.err.find("ffmpeg is not installed") != std::string::npos);
  CHECK(fs::exists(out / "f" / "frame_000005.png"));
  CHECK_FALSE(fs::exists(out / "v.mp4"));
  fs::remove_all(out);
}

#ifdef AUTORVO_HAVE_RENDERER

TEST_CASE("render: frames do not change the simulation (trajectories.csv byte-identical)") {
  SKIP_WITHOUT_GL();
  const fs::path out = freshDir("identical");
  const std::string base = "run " + sceneFile("head-on.json") + " --steps 45 -q";
  const RenderCliResult a = autorvo(base + " --out " + (out / "plain").string());
  REQUIRE_MESSAGE(a.rc == 0, a.err);
  const RenderCliResult b = autorvo(base + " --out " + (out / "framed").string() + " --frames " +
                                    (out / "framed" / "f").string() +
                                    " --frame-every 5 --size 320x240 --trails 2 --overlay disks,links,ids");
  REQUIRE_MESSAGE(b.rc == 0, b.err);
  const std::string csv_a = readAll(out / "plain" / "trajectories.csv");
  CHECK(csv_a.size() > 100);
  CHECK(csv_a == readAll(out / "framed" / "trajectories.csv"));
  int frames = 0;
  for (const auto& e : fs::directory_iterator(out / "framed" / "f")) frames += e.path().extension() == ".png";
  CHECK(frames == 10);  // steps 0, 5, ..., 45
  fs::remove_all(out);
}

TEST_CASE("render: the image has the right size and each agent's type colour in its footprint") {
  SKIP_WITHOUT_GL();
  const fs::path out = freshDir("image");
  { std::ofstream(out / "two.json") << kTwoAgentScene; }
  const RenderCliResult r = autorvo("run " + (out / "two.json").string() +
                                    " --steps 0 -q --out " + (out / "run").string() + " --frames " +
                                    (out / "f").string() + " --size 320x240 --view -7,-3,7,3");
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const Image img = loadPng(out / "f" / "frame_000000.png");
  CHECK(img.width == 320);
  CHECK(img.height == 240);
  CHECK(img.channels == 3);  // RGB: no semi-transparent alpha (build-stack.md P7)

  // Not blank: a fair share of pixels differ from the white ground.
  int non_white = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      non_white += maxChannelDiff(img.at(x, y), {255, 255, 255}) > 8;
  CHECK(non_white > 400);

  const Mapping map = fitView(-7, -3, 7, 3, 320, 240);
  const std::array<int, 3> car = assetColour("car"), ped = assetColour("pedestrian");
  // The car's footprint centre and a point 1 m behind it (its body is 4.5 m long).
  for (double dx : {0.0, -1.0}) {
    const auto p = map.pixel(-4 + dx, 0);
    CHECK_MESSAGE(maxChannelDiff(img.at(p[0], p[1]), car) <= 3,
                  "car pixel " << p[0] << "," << p[1]);
  }
  const auto q = map.pixel(4, 0);
  CHECK_MESSAGE(maxChannelDiff(img.at(q[0], q[1]), ped) <= 3, "pedestrian pixel " << q[0] << "," << q[1]);
  // Between them the ground is white, and the colours are not swapped.
  const auto mid = map.pixel(0, 0);
  CHECK(maxChannelDiff(img.at(mid[0], mid[1]), {255, 255, 255}) <= 1);
  CHECK(maxChannelDiff(car, ped) > 40);
  fs::remove_all(out);
}

TEST_CASE("render: a re-render from trajectories.csv matches the frames rendered during the run") {
  SKIP_WITHOUT_GL();
  const fs::path out = freshDir("rerender");
  const std::string frame_opts = " --frame-every 10 --size 320x240 --trails 1.5 --overlay disks,links,ids";
  const RenderCliResult r = autorvo("run " + sceneFile("car-crossing-pedestrians.json") +
                                    " --steps 60 -q --out " + (out / "run").string() + " --frames " +
                                    (out / "live").string() + frame_opts);
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const RenderCliResult rr = autorvo("render " + (out / "run").string() + " -q --frames " +
                                     (out / "again").string() + frame_opts);
  REQUIRE_MESSAGE(rr.rc == 0, rr.err);
  int compared = 0;
  for (int i = 0; i <= 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    REQUIRE(fs::exists(out / "live" / name));
    REQUIRE(fs::exists(out / "again" / name));
    const Image a = loadPng(out / "live" / name), b = loadPng(out / "again" / name);
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    int worst = 0;
    for (std::size_t k = 0; k < a.rgb.size(); ++k) worst = std::max(worst, std::abs(a.rgb[k] - b.rgb[k]));
    CHECK_MESSAGE(worst <= 1, name << " differs by " << worst << " levels");
    ++compared;
  }
  CHECK(compared == 7);
  CHECK_FALSE(fs::exists(out / "again" / "frame_000007.png"));
  fs::remove_all(out);
}

TEST_CASE("render: bench-render measures and reports frames per second") {
  SKIP_WITHOUT_GL();
  const RenderCliResult r = autorvo("bench-render --agents 12 --frames 3 --size 160x120 --trails 0.5");
  CHECK_MESSAGE(r.rc == 0, r.err);
  CHECK(r.out.find("12 agents") != std::string::npos);
  CHECK(r.out.find("frames/s") != std::string::npos);
}

#endif  // AUTORVO_HAVE_RENDERER

TEST_CASE("render: --overlay fans,samples draws the AutoRVO inspection (fan spaces, candidates)") {
  SKIP_WITHOUT_GL();
  const fs::path out = freshDir("inspect");
  const std::string base = "run " + sceneFile("head-on.json") +
                           " --method autorvo --steps 3 -q --size 320x240 --view -25,-8,25,8";
  const RenderCliResult plain = autorvo(base + " --out " + (out / "r0").string() + " --frames " +
                                        (out / "f0").string());
  REQUIRE_MESSAGE(plain.rc == 0, plain.err);
  const RenderCliResult over =
      autorvo(base + " --out " + (out / "r1").string() + " --frames " + (out / "f1").string() +
              " --overlay fans,samples");
  REQUIRE_MESSAGE(over.rc == 0, over.err);
  const Image a = loadPng(out / "f0" / "frame_000003.png");
  const Image b = loadPng(out / "f1" / "frame_000003.png");
  REQUIRE(a.rgb.size() == b.rgb.size());
  int changed = 0, greenish = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      changed += maxChannelDiff(a.at(x, y), b.at(x, y)) > 10;
      const auto c = b.at(x, y);
      // Free fan space: translucent green over white.
      greenish += c[1] > c[0] + 20 && c[1] > c[2] + 20;
    }
  CHECK_MESSAGE(changed > 500, "overlay changed only " << changed << " pixels");
  CHECK(greenish > 200);
  // The simulation itself is untouched by the inspection.
  CHECK(readAll(out / "r0" / "trajectories.csv") == readAll(out / "r1" / "trajectories.csv"));
  fs::remove_all(out);
}

TEST_CASE("run --compress: trajectories.csv.gz round-trips through render and scene-from-run") {
  const fs::path out = freshDir("compress");
  const std::string run = "run " + sceneFile("car-crossing-pedestrians.json") + " --steps 60 -q";
  REQUIRE(autorvo(run + " --out " + (out / "plain").string()).rc == 0);
  // Into a folder that holds a previous plain run: the stale trajectories.csv goes.
  fs::copy(out / "plain", out / "gz");
  const RenderCliResult r = autorvo(run + " --compress --out " + (out / "gz").string());
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  CHECK_FALSE(fs::exists(out / "gz" / "trajectories.csv"));
  const std::string plain = readAll(out / "plain" / "trajectories.csv");
  const std::string gz = readAll(out / "gz" / "trajectories.csv.gz");
  CHECK(arvo::isGzip(gz));
  CHECK(gz.size() * 3 < plain.size());
  CHECK(arvo::gunzip(gz, "trajectories.csv.gz") == plain);  // the same bytes, compressed

  for (const char* d : {"plain", "gz"}) {
    const RenderCliResult s = autorvo("scene-from-run " + (out / d).string() + " --at 1 --out " +
                                      (out / (std::string(d) + "-scene.json")).string());
    REQUIRE_MESSAGE(s.rc == 0, s.err);
  }
  // The same scene but for the run folder named in its description.
  std::string from_plain = readAll(out / "plain-scene.json");
  const std::string plain_dir = (out / "plain").string();
  from_plain.replace(from_plain.find(plain_dir), plain_dir.size(), (out / "gz").string());
  CHECK(from_plain == readAll(out / "gz-scene.json"));

  if (noGlReason().empty()) {
    const RenderCliResult rr = autorvo("render " + (out / "gz").string() + " -q --frames " +
                                       (out / "frames").string() + " --frame-every 10 --size 160x120");
    REQUIRE_MESSAGE(rr.rc == 0, rr.err);
    CHECK(fs::exists(out / "frames" / "frame_000006.png"));
    CHECK_FALSE(fs::exists(out / "frames" / "frame_000007.png"));
  }
  // A gzip file cut short is named in the error (exit 3), not read as a shorter run.
  fs::resize_file(out / "gz" / "trajectories.csv.gz", gz.size() / 2);
  const RenderCliResult cut = autorvo("scene-from-run " + (out / "gz").string() + " --at 1 --out " +
                                      (out / "cut.json").string());
  CHECK(cut.rc == 3);
  CHECK(cut.err.find("trajectories.csv.gz") != std::string::npos);
  CHECK(cut.err.find("truncated") != std::string::npos);
  fs::remove_all(out);
}
