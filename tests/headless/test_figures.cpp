// `autorvo figures` as scripts/figures runs it, on a fast manifest (tests/data/figures/): every
// figure kind writes a non-blank PNG of the asked size and its CSV, and the figures show what
// they claim (tyres, overlapping disks marked red, fan spaces, the methods' path colours).
// Skipped, with the reason, when no OSMesa context can be made.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "../scratch_dirs.hpp"
#include <vector>

#ifdef AUTORVO_HAVE_RENDERER
#include <stb_image.h>
#endif

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int rc = -1;
  std::string out, err;
};

Result runCli(const std::string& args) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() /
                       ("autorvo-figio-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::create_directories(dir);
  const std::string cmd = std::string(AUTORVO_CLI) + " " + args + " >" + (dir / "out").string() +
                          " 2>" + (dir / "err").string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  fs::remove_all(dir);
  return r;
}

std::string glReason() {
#ifndef AUTORVO_HAVE_RENDERER
  return "autorvo was built without the renderer";
#else
  static const std::string why = [] {
    const Result r = runCli("gl-info");
    return r.rc == 0 ? std::string() : "no OSMesa context: " + r.err;
  }();
  return why;
#endif
}

const std::string kManifest = std::string(AUTORVO_SOURCE_DIR) + "/tests/data/figures/manifest-fast.json";

#ifdef AUTORVO_HAVE_RENDERER
struct Png {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = (std::size_t(y) * w + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  /// Pixels within `tol` (max channel difference) of colour c, in columns [x0, x1).
  int count(const std::array<int, 3>& c, int tol, int x0 = 0, int x1 = -1) const {
    if (x1 < 0) x1 = w;
    int n = 0;
    for (int y = 0; y < h; ++y)
      for (int x = x0; x < x1; ++x) {
        const auto p = at(x, y);
        if (std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol) ++n;
      }
    return n;
  }
  int distinctColours() const {
    std::set<int> s;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) s.insert(rgb[i] << 16 | rgb[i + 1] << 8 | rgb[i + 2]);
    return static_cast<int>(s.size());
  }
};

Png load(const fs::path& p) {
  Png img;
  int ch = 0;
  unsigned char* d = stbi_load(p.string().c_str(), &img.w, &img.h, &ch, 3);
  REQUIRE_MESSAGE(d != nullptr, "cannot decode " << p.string());
  img.rgb.assign(d, d + std::size_t(img.w) * img.h * 3);
  stbi_image_free(d);
  return img;
}

/// Runs the fast manifest once for every case below.
const fs::path& figuresOut() {
  static const fs::path out = [] {
    const fs::path d = fs::temp_directory_path() / ("autorvo-figures-" + std::to_string(::getpid()));
    fs::remove_all(d);
    arvo::testing::removeAtExit(d);
    const Result r = runCli("figures --manifest " + kManifest + " --out " + d.string() + " --quiet");
    INFO("stderr: " << r.err);
    REQUIRE(r.rc == 0);
    return d;
  }();
  return out;
}

nlohmann::json facts(const std::string& id) {
  const auto j = nlohmann::json::parse(slurp(figuresOut() / "figures.json"));
  for (const auto& f : j["figures"])
    if (f["id"] == id) return f;
  FAIL("no figure " << id << " in figures.json");
  return {};
}

int csvRows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  int n = -1;  // header
  while (std::getline(in, line))
    if (!line.empty()) ++n;
  return n;
}
#endif

#define SKIP_WITHOUT_GL_FIG()                \
  do {                                       \
    const std::string why = glReason();      \
    if (!why.empty()) {                      \
      MESSAGE("skipped: " << why);           \
      return;                                \
    }                                        \
  } while (0)

}  // namespace

TEST_CASE("figures: every kind writes a non-blank PNG of the asked size and its CSV") {
  SKIP_WITHOUT_GL_FIG();
#ifdef AUTORVO_HAVE_RENDERER
  const fs::path& out = figuresOut();
  struct Expect {
    const char* id;
    int w, h;  // panel size x panels (grid of `cols` with 8 px gaps)
  };
  for (const Expect& e : {Expect{"snap", 400, 300}, Expect{"disks", 2 * 300 + 8, 300},
                          Expect{"reps", 800, 260}, Expect{"fans", 2 * 300 + 8, 300},
                          Expect{"seq", 3 * 240 + 16, 180}, Expect{"paths", 400, 300}}) {
    CAPTURE(e.id);
    const Png img = load(out / (std::string(e.id) + ".png"));
    CHECK(img.w == e.w);
    CHECK(img.h == e.h);
    CHECK(img.distinctColours() > 20);  // not blank
    CHECK(csvRows(out / (std::string(e.id) + ".csv")) > 0);
  }
  CHECK_FALSE(fs::exists(out / "timing.png"));  // scripts/figures plots timing, not this command
#endif
}

TEST_CASE("figures: the representations figure draws brown tyres and every type colour") {
  SKIP_WITHOUT_GL_FIG();
#ifdef AUTORVO_HAVE_RENDERER
  const Png img = load(figuresOut() / "reps.png");
  CHECK(img.count({115, 66, 26}, 6) > 40);    // tyres
  CHECK(img.count({51, 102, 230}, 6) > 200);  // car blue
  CHECK(img.count({242, 217, 26}, 6) > 100);  // tricycle yellow
  CHECK(img.count({255, 115, 191}, 6) > 30);  // bicycle pink
  CHECK(img.count({51, 204, 51}, 6) > 5);     // pedestrian green
  // 4 car + 3 tricycle + 2 bicycle tyres listed in the CSV.
  std::ifstream in(figuresOut() / "reps.csv");
  std::string line;
  int tyres = 0;
  while (std::getline(in, line)) tyres += line.find(",tyre,") != std::string::npos;
  CHECK(tyres == 9);
#endif
}

TEST_CASE("figures: overlapping bounding disks are counted and drawn red where CTMATs stay apart") {
  SKIP_WITHOUT_GL_FIG();
#ifdef AUTORVO_HAVE_RENDERER
  const auto f = facts("disks");
  // The two cars 2.4 m apart: disks (2 x 2.42 m) overlap, CTMATs (1.8 m wide) do not.
  CHECK(f["disk_overlap_pairs"].get<int>() >= 1);
  CHECK(f["ctmat_overlap_pairs"].get<int>() == 0);
  CHECK(f["ctmat_min_separation_m"].get<double>() > 0.4);
  const Png img = load(figuresOut() / "disks.png");
  CHECK(img.count({217, 26, 26}, 12, 0, 300) > 50);  // red rings in panel (a)
  CHECK(img.count({217, 26, 26}, 12, 308, 608) < 5); // none in panel (b)
  std::ifstream in(figuresOut() / "disks.csv");
  std::string line, header;
  std::getline(in, header);
  CHECK(header.find("ctmat_separation_m") != std::string::npos);
  int overlapping = 0;
  while (std::getline(in, line)) overlapping += line.find(",1,0") != std::string::npos;
  CHECK(overlapping == f["disk_overlap_pairs"].get<int>());
#endif
}

TEST_CASE("figures: the fan-space cases show a free goal direction and a detour") {
  SKIP_WITHOUT_GL_FIG();
#ifdef AUTORVO_HAVE_RENDERER
  const auto f = facts("fans");
  REQUIRE(f["cases"].size() == 2);
  CHECK(f["cases"][0]["goal_free"].get<bool>());
  CHECK_FALSE(f["cases"][0]["detour"].get<bool>());
  CHECK_FALSE(f["cases"][1]["goal_free"].get<bool>());
  CHECK(f["cases"][1]["detour"].get<bool>());
  const Png img = load(figuresOut() / "fans.png");
  // Free fan space: yellow at 60 % over white -> (255, 232, 117) where nothing else is drawn.
  CHECK(img.count({255, 232, 117}, 10, 0, 300) > 100);
  CHECK(img.count({255, 232, 117}, 10, 308, 608) > 100);
#endif
}

TEST_CASE("figures: the trajectories figure draws each method in the paper's colour") {
  SKIP_WITHOUT_GL_FIG();
#ifdef AUTORVO_HAVE_RENDERER
  const Png img = load(figuresOut() / "paths.png");
  CHECK(img.count({242, 199, 0}, 10) > 120);   // AutoRVO yellow
  CHECK(img.count({140, 51, 191}, 10) > 120);  // CND purple
  CHECK(img.count({255, 128, 0}, 10) > 120);   // ORCA orange
  const std::string csv = slurp(figuresOut() / "paths.csv");
  for (const char* m : {"\nautorvo,", "\ncnd,", "\norca,"}) CHECK(csv.find(m) != std::string::npos);
#endif
}

TEST_CASE("figures: a bad manifest is an input error naming the file and the JSON pointer") {
  SKIP_WITHOUT_GL_FIG();
  const fs::path dir = fs::temp_directory_path() / ("autorvo-figbad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream(dir / "m.json") << R"({"format": "autorvo-figures", "figures": [{"id": "x", "kind": "sequence", "scene": "nope.json", "times": "7"}]})";
  }
  Result r = runCli("figures --manifest " + (dir / "m.json").string() + " --out " + (dir / "o").string());
  CHECK(r.rc == 3);
  CHECK(r.err.find("m.json") != std::string::npos);
  {
    std::ofstream(dir / "m.json") << R"({"format": "autorvo-figures", "figures": [{"id": "x", "kind": "pie"}]})";
  }
  r = runCli("figures --manifest " + (dir / "m.json").string() + " --out " + (dir / "o").string());
  CHECK(r.rc == 3);
  CHECK(r.err.find("/figures/0/kind") != std::string::npos);
  r = runCli("figures --manifest " + kManifest + " --only nosuch --out " + (dir / "o").string());
  CHECK(r.rc == 2);
  fs::remove_all(dir);
}
