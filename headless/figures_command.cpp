// `autorvo figures`: the paper's figures 1b-6 from committed scenes and one manifest
// (figures/manifest.json), each as a PNG plus the CSV behind it. Fig. 7 (timing) is plotted by
// scripts/figures with matplotlib from the benchmark's CSV; this command skips "timing" entries.
// docs/figures.md describes the manifest and every figure.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "engine/core/build_info.hpp"
#include "headless/cli.hpp"

#ifdef AUTORVO_HAVE_RENDERER
#include <stb_image_write.h>

#include "autorvo/inspection.hpp"
#include "autorvo/inspection_overlay.hpp"
#include "autorvo/registry.hpp"
#include "engine/core/contact_check.hpp"
#include "engine/data/import.hpp"
#include "engine/core/io.hpp"
#include "engine/core/kinematics.hpp"
#include "engine/eval/metrics.hpp"
#include "engine/render/renderer.hpp"
#include "engine/data/tracks.hpp"
#include "headless/osmesa_context.hpp"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace arvo::cli {

void FigureCommands::add(CLI::App& app) {
  cmd = app.add_subcommand("figures",
                           "render the paper's figures (PNG + CSV each) from a manifest of committed scenes");
  cmd->add_option("--manifest", opt.manifest, "figure manifest (JSON)")->capture_default_str();
  cmd->add_option("--out", opt.out, "output folder")->capture_default_str();
  cmd->add_option("--only", opt.only, "comma list of figure ids to make (default: all)");
  cmd->add_option("--data", opt.data,
                  "real-data root for windows (default: the manifest's data_root)");
  cmd->add_option("--threads", opt.threads, "decide-phase threads (results do not depend on it)")
      ->capture_default_str();
  cmd->add_flag("--list", opt.list, "print the manifest's figures and exit");
  cmd->add_flag("--quiet,-q", opt.quiet, "print nothing but errors");
}

#ifndef AUTORVO_HAVE_RENDERER
int FigureCommands::dispatch() const {
  if (!cmd || !*cmd) return -1;
  std::cerr << "autorvo: figures needs the renderer (built with AUTORVO_BUILD_RENDERER=OFF)\n";
  return kRuntimeFailure;
}
#else

namespace {

using render::Rgba;

// ---------------------------------------------------------------------------------------------
// Manifest access with errors that name the file and the JSON pointer.

struct Manifest {
  std::string path;
  fs::path dir;  ///< relative paths in the manifest are relative to this folder
  json doc;
};

[[noreturn]] void bad(const Manifest& m, const std::string& pointer, const std::string& what) {
  InputError e;
  e.file = m.path;
  e.pointer = pointer;
  e.message = what;
  throw InputErrors({e});
}

const json& member(const Manifest& m, const json& obj, const std::string& ptr, const char* key) {
  if (!obj.contains(key)) bad(m, ptr + "/" + key, "missing");
  return obj[key];
}
std::string str(const Manifest& m, const json& obj, const std::string& ptr, const char* key,
                const std::optional<std::string>& def = std::nullopt) {
  if (!obj.contains(key)) {
    if (def) return *def;
    bad(m, ptr + "/" + key, "missing (expected a string)");
  }
  if (!obj[key].is_string()) bad(m, ptr + "/" + key, "expected a string");
  return obj[key].get<std::string>();
}
double num(const Manifest& m, const json& obj, const std::string& ptr, const char* key,
           std::optional<double> def = std::nullopt) {
  if (!obj.contains(key)) {
    if (def) return *def;
    bad(m, ptr + "/" + key, "missing (expected a number)");
  }
  if (!obj[key].is_number()) bad(m, ptr + "/" + key, "expected a number");
  return obj[key].get<double>();
}
std::vector<double> nums(const Manifest& m, const json& obj, const std::string& ptr,
                         const char* key, std::size_t n_min, std::size_t n_max) {
  const json& a = member(m, obj, ptr, key);
  if (!a.is_array() || a.size() < n_min || a.size() > n_max)
    bad(m, ptr + "/" + key,
        "expected an array of " + std::to_string(n_min) + ".." + std::to_string(n_max) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) bad(m, ptr + "/" + key + "/" + std::to_string(i), "expected a number");
    out.push_back(a[i].get<double>());
  }
  return out;
}
std::vector<std::string> strs(const Manifest& m, const json& obj, const std::string& ptr,
                              const char* key) {
  const json& a = member(m, obj, ptr, key);
  if (!a.is_array() || a.empty()) bad(m, ptr + "/" + key, "expected a non-empty array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_string()) bad(m, ptr + "/" + key + "/" + std::to_string(i), "expected a string");
    out.push_back(a[i].get<std::string>());
  }
  return out;
}
std::string pathOf(const Manifest& m, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (m.dir / p).lexically_normal().string();
}
std::pair<int, int> sizeOf(const Manifest& m, const json& fig, const std::string& ptr,
                           const std::string& def) {
  const std::string s = str(m, fig, ptr, "size", def);
  int w = 0, h = 0;
  const std::string err = render::parseImageSize(s, w, h);
  if (!err.empty()) bad(m, ptr + "/size", err.substr(err.find("expects")));
  return {w, h};
}
std::optional<render::ViewRect> viewOf(const Manifest& m, const json& fig, const std::string& ptr) {
  if (!fig.contains("view")) return std::nullopt;
  const std::vector<double> v = nums(m, fig, ptr, "view", 4, 4);
  render::ViewRect r{{std::min(v[0], v[2]), std::min(v[1], v[3])},
                     {std::max(v[0], v[2]), std::max(v[1], v[3])}};
  if (!r.valid()) bad(m, ptr + "/view", "x0,y0,x1,y1 with zero width or height");
  return r;
}

// ---------------------------------------------------------------------------------------------
// Images: RGB8, top row first.

struct Image {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  Image() = default;
  Image(int w_, int h_, std::uint8_t fill = 255) : w(w_), h(h_), rgb(std::size_t(w_) * h_ * 3, fill) {}
};

/// Panels side by side in rows of `cols`, separated by `gap` white pixels.
Image grid(const std::vector<Image>& panels, int cols, int gap = 8) {
  const int n = static_cast<int>(panels.size());
  const int rows = (n + cols - 1) / cols;
  std::vector<int> col_w(cols, 0), row_h(rows, 0);
  for (int i = 0; i < n; ++i) {
    col_w[i % cols] = std::max(col_w[i % cols], panels[i].w);
    row_h[i / cols] = std::max(row_h[i / cols], panels[i].h);
  }
  int W = gap * (cols - 1), H = gap * (rows - 1);
  for (int c : col_w) W += c;
  for (int r : row_h) H += r;
  Image out(W, H, 255);
  int y = 0;
  for (int r = 0; r < rows; ++r) {
    int x = 0;
    for (int c = 0; c < cols && r * cols + c < n; ++c) {
      const Image& p = panels[r * cols + c];
      for (int yy = 0; yy < p.h; ++yy)
        std::copy_n(&p.rgb[std::size_t(yy) * p.w * 3], std::size_t(p.w) * 3,
                    &out.rgb[(std::size_t(y + yy) * W + x) * 3]);
      x += col_w[c] + gap;
    }
    y += row_h[r] + gap;
  }
  return out;
}

void writePng(const std::string& path, const Image& img) {
  std::string data;
  stbi_write_png_compression_level = 8;
  auto sink = [](void* ctx, void* bytes, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(bytes), std::size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &data, img.w, img.h, 3, img.rgb.data(), img.w * 3))
    throw std::runtime_error(path + ": PNG encoding failed");
  writeFileAtomic(path, data);
}

/// One OSMesa context large enough for every panel, and the renderer.
class Painter {
 public:
  Painter(int max_w, int max_h) {
    std::string err;
    ctx_ = OsmesaContext::create(max_w, max_h, &err);
    if (!ctx_) throw std::runtime_error("no OSMesa context: " + err);
    if (!renderer_.init(&err)) throw std::runtime_error("renderer: " + err);
    max_w_ = max_w;
    max_h_ = max_h;
  }
  Image paint(const render::RenderScene& scene, const render::Camera& cam,
              const render::RenderStyle& style = {}) {
    if (cam.width > max_w_ || cam.height > max_h_)
      throw std::runtime_error("panel larger than the figure context");
    renderer_.draw(scene, cam, style);
    std::vector<std::uint8_t> rgba(std::size_t(cam.width) * cam.height * 4);
    render::Renderer::readPixelsRgba(cam.width, cam.height, rgba.data());
    Image img(cam.width, cam.height);
    for (int y = 0; y < cam.height; ++y) {
      const std::uint8_t* src = &rgba[std::size_t(cam.height - 1 - y) * cam.width * 4];
      std::uint8_t* dst = &img.rgb[std::size_t(y) * cam.width * 3];
      for (int x = 0; x < cam.width; ++x) {
        dst[3 * x] = src[4 * x];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
    return img;
  }

 private:
  std::unique_ptr<OsmesaContext> ctx_;
  render::Renderer renderer_;
  int max_w_ = 0, max_h_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Simulations, shared between figures (same scene, method and seed).

struct Sample {
  AgentId id;
  int type;
  Vec2 c;  ///< footprint centre (m)
  double heading, v, steer;
};

struct SimRun {
  Scene scene;
  std::unique_ptr<World> world;  ///< final state: types, goals, obstacles
  std::vector<std::vector<Sample>> steps;  ///< steps[k] at t = k dt, k = 0 .. K
  std::map<AgentId, std::pair<Vec2, double>> goals;  ///< goal and tolerance
  json metrics;
  double wall_s = 0.0;
  double dt() const { return scene.dt; }
  std::size_t stepAt(double t) const {
    const auto k = static_cast<std::size_t>(std::llround(t / scene.dt));
    return std::min(k, steps.size() - 1);
  }
};

std::vector<Sample> samplesOf(const World& w) {
  std::vector<Sample> out;
  out.reserve(w.agents().size());
  for (const Agent& a : w.agents()) {
    const AgentType& t = w.types()[a.type_index];
    out.push_back({a.id, a.type_index, footprintCentreOf(t, a.state), a.state.theta, a.state.v,
                   t.motion == MotionModel::Car ? a.state.phi : 0.0});
  }
  return out;
}

std::unique_ptr<SimRun> simulate(Scene scene, const std::string& method, double duration,
                                 int threads, bool quiet) {
  auto run = std::make_unique<SimRun>();
  scene.method = method;
  run->scene = scene;
  run->world = std::make_unique<World>(makeWorld(scene, threads));
  World& world = *run->world;
  world.setMethod(makeMethod(method));
  for (const Agent& a : world.agents()) run->goals[a.id] = {a.goal, a.goal_tolerance};
  ContactChecker checker(world.obstacles());
  ContactReport report;
  std::vector<std::int64_t> ids;
  for (const Agent& a : world.agents()) ids.push_back(a.id);
  MetricsRecorder metrics(world.params());
  metrics.begin(world);
  run->steps.push_back(samplesOf(world));
  const auto steps = static_cast<std::int64_t>(std::llround(duration / scene.dt));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 1; k <= steps; ++k) {
    world.step();
    checker.check(world.shapes(), report, &ids, 0.0);
    metrics.afterStep(world, report);
    run->steps.push_back(samplesOf(world));
  }
  run->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run->metrics = metrics.result();
  if (!quiet)
    std::printf("  simulated %s with %s: %zu agents, %.1f s in %.1f s wall, collision_pairs %s\n",
                scene.name.c_str(), method.c_str(), world.agents().size(), world.time(),
                run->wall_s, run->metrics.value("collision_pairs", json()).dump().c_str());
  return run;
}

// ---------------------------------------------------------------------------------------------
// Scene building helpers.

Rgba rgb(float r, float g, float b, float a = 1.f) { return {r, g, b, a}; }
Rgba lighter(const Rgba& c, float t) {
  return {c.r + (1.f - c.r) * t, c.g + (1.f - c.g) * t, c.b + (1.f - c.b) * t, c.a};
}

const Rgba kInk = rgb(0.1f, 0.1f, 0.1f);
const Rgba kRed = rgb(0.85f, 0.1f, 0.1f);
const Rgba kTyre = rgb(0.45f, 0.26f, 0.10f);  // brown, as in the paper's Fig. 3

/// The agents of one recorded step, with goals and (optionally) trails of `trail_s` seconds.
void frameAt(const SimRun& run, std::size_t k, double trail_s, render::RenderScene& rs) {
  const World& w = *run.world;
  rs.clearFrame();
  rs.time = static_cast<double>(k) * run.dt();
  for (const Sample& s : run.steps[k]) {
    const auto g = run.goals.find(s.id);
    std::optional<Vec2> goal;
    double tol = 1.0;
    if (g != run.goals.end()) {
      goal = g->second.first;
      tol = g->second.second;
    }
    render::addAgent(rs, w.types()[s.type], s.type, s.id, s.c, s.heading, goal, tol);
  }
  if (trail_s > 0.0) {
    render::TrailHistory trails(trail_s);
    const auto back = static_cast<std::size_t>(std::ceil(trail_s / run.dt()));
    for (std::size_t j = k > back ? k - back : 0; j <= k; ++j)
      for (const Sample& s : run.steps[j]) trails.add(s.id, s.type, double(j) * run.dt(), s.c);
    trails.prune(rs.time);
    trails.appendTo(rs.time, rs);
  }
}

void beginFor(const SimRun& run, render::RenderScene& rs) {
  const World& w = *run.world;
  render::beginScene(rs, w.types(), w.obstacles(),
                     render::ViewRect{run.scene.bounds_min, run.scene.bounds_max});
}

/// Rectangle around points, padded by `pad` metres.
render::ViewRect fitPoints(const std::vector<Vec2>& pts, double pad) {
  render::ViewRect r{{1e300, 1e300}, {-1e300, -1e300}};
  for (Vec2 p : pts) {
    r.min.x = std::min(r.min.x, p.x);
    r.min.y = std::min(r.min.y, p.y);
    r.max.x = std::max(r.max.x, p.x);
    r.max.y = std::max(r.max.y, p.y);
  }
  if (!r.valid()) return {{-10, -10}, {10, 10}};
  r.min -= Vec2{pad, pad};
  r.max += Vec2{pad, pad};
  return r;
}

/// Start positions, goals and the positions at the listed steps.
render::ViewRect fitRun(const SimRun& run, const std::vector<std::size_t>& ks) {
  std::vector<Vec2> pts;
  double pad = 1.0;
  for (const Sample& s : run.steps.front()) pts.push_back(s.c);
  for (const auto& [id, g] : run.goals) pts.push_back(g.first);
  for (std::size_t k : ks)
    for (const Sample& s : run.steps[k]) pts.push_back(s.c);
  for (const AgentType& t : run.world->types()) pad = std::max(pad, t.bounding_radius + 1.0);
  return fitPoints(pts, pad);
}

std::string fmt(double v, int prec = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string trajectoryRows(const SimRun& run, std::size_t k0, std::size_t k1, std::size_t every) {
  std::string csv = "frame,t,id,type,x,y,heading,speed,steer\n";
  for (std::size_t k = k0; k <= k1; ++k) {
    if ((k - k0) % every != 0 && k != k1) continue;
    for (const Sample& s : run.steps[k])
      csv += std::to_string(k) + "," + fmt(double(k) * run.dt()) + "," + std::to_string(s.id) +
             "," + run.world->types()[s.type].name + "," + fmt(s.c.x) + "," + fmt(s.c.y) + "," +
             fmt(s.heading, 6) + "," + fmt(s.v) + "," + fmt(s.steer, 6) + "\n";
  }
  return csv;
}

// ---------------------------------------------------------------------------------------------

struct Context {
  const Manifest* manifest = nullptr;
  fs::path out;
  std::string data_root;
  int threads = 1;
  bool quiet = false;
  std::map<std::string, std::unique_ptr<SimRun>> runs;
  std::map<std::string, double> need;  ///< key -> longest simulated time any figure asks for
  std::unique_ptr<Painter> painter;
  json summary = json::array();

  static std::string key(const std::string& scene, const std::string& method) {
    return scene + "|" + method;
  }
  SimRun& run(const std::string& scene_path, const std::string& method) {
    const std::string k = key(scene_path, method);
    auto it = runs.find(k);
    if (it != runs.end()) return *it->second;
    Scene scene = loadScene(scene_path, builtinTypes());
    if (!MethodRegistry::instance().find(method))
      bad(*manifest, "", "unknown method '" + method + "' (see autorvo list-methods)");
    double d = need.count(k) ? need[k] : scene.duration;
    if (!std::isfinite(d)) d = scene.duration;
    auto r = simulate(scene, method, d, threads, quiet);
    SimRun& ref = *r;
    runs[k] = std::move(r);
    return ref;
  }
  Painter& paint() {
    if (!painter) painter = std::make_unique<Painter>(2000, 1400);
    return *painter;
  }
  void save(const std::string& id, const Image& img, const std::map<std::string, std::string>& csvs,
            const json& facts) {
    fs::create_directories(out);
    const std::string png = (out / (id + ".png")).string();
    writePng(png, img);
    json files = json::array({png});
    for (const auto& [suffix, text] : csvs) {
      const std::string p = (out / (id + suffix + ".csv")).string();
      writeFileAtomic(p, text);
      files.push_back(p);
    }
    json entry = facts;
    entry["id"] = id;
    entry["files"] = files;
    summary.push_back(entry);
    if (!quiet) {
      std::printf("%s: %dx%d", id.c_str(), img.w, img.h);
      for (std::size_t i = 0; i < files.size(); ++i)
        std::printf("%s%s", i ? ", " : "  ", files[i].get<std::string>().c_str());
      std::printf("\n");
    }
  }
};

// Fig. 1b: one frame of a dense mixed scene with trails.
void figSnapshot(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const double t = num(m, fig, ptr, "time");
  const double trails = num(m, fig, ptr, "trails", 5.0);
  const auto [w, h] = sizeOf(m, fig, ptr, "1600x1000");
  SimRun& run = cx.run(pathOf(m, str(m, fig, ptr, "scene")), str(m, fig, ptr, "method", "autorvo"));
  const std::size_t k = run.stepAt(t);
  render::RenderScene rs;
  beginFor(run, rs);
  frameAt(run, k, trails, rs);
  rs.caption = str(m, fig, ptr, "caption", run.scene.name + " / " + run.scene.method);
  const render::ViewRect view = viewOf(m, fig, ptr).value_or(fitRun(run, {k}));
  const Image img = cx.paint().paint(rs, render::Camera::fit(view, w, h));
  const std::size_t back = static_cast<std::size_t>(std::ceil(trails / run.dt()));
  cx.save(id, img, {{"", trajectoryRows(run, k > back ? k - back : 0, k, 1)}},
          {{"scene", run.scene.path}, {"method", run.scene.method}, {"time", double(k) * run.dt()},
           {"agents", run.steps[k].size()}, {"metrics", run.metrics}});
}

// Fig. 2: the same configuration as bounding disks and as CTMATs; overlapping disks marked.
void figDisks(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const double t = num(m, fig, ptr, "time");
  const auto [w, h] = sizeOf(m, fig, ptr, "900x900");
  SimRun& run = cx.run(pathOf(m, str(m, fig, ptr, "scene")), str(m, fig, ptr, "method", "autorvo"));
  const std::size_t k = run.stepAt(t);
  const World& world = *run.world;
  const auto& types = world.types();

  render::RenderScene ctmat;
  beginFor(run, ctmat);
  frameAt(run, k, 0.0, ctmat);
  const auto disk_pairs = render::overlappingDisks(ctmat, types);
  std::vector<bool> overlaps(ctmat.agents.size(), false);
  for (const auto& [i, j] : disk_pairs) overlaps[i] = overlaps[j] = true;

  // Exact CTMAT separation of every pair whose disks overlap (and the minimum over all pairs).
  std::vector<PlacedShape> shapes;
  for (const Sample& s : run.steps[k]) {
    const AgentType& ty = types[s.type];
    shapes.push_back(placeShape(ty.shape, Pose{s.c - rotate(ty.footprintCentre(), s.heading), s.heading}));
  }
  int ctmat_overlaps = 0;
  double min_sep = 1e300;
  std::string csv = "a,b,type_a,type_b,centre_distance_m,disk_gap_m,ctmat_separation_m,disks_overlap,ctmats_overlap\n";
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (std::size_t j = i + 1; j < shapes.size(); ++j) {
      const Sample& a = run.steps[k][i];
      const Sample& b = run.steps[k][j];
      const double dist = norm(a.c - b.c);
      const double gap = dist - types[a.type].bounding_radius - types[b.type].bounding_radius;
      if (gap > 1.0) continue;  // far pairs: neither overlaps
      const double sep = shapeSeparation(shapes[i], shapes[j]);
      min_sep = std::min(min_sep, sep);
      if (sep < 0.0) ++ctmat_overlaps;
      csv += std::to_string(a.id) + "," + std::to_string(b.id) + "," + types[a.type].name + "," +
             types[b.type].name + "," + fmt(dist) + "," + fmt(gap) + "," + fmt(sep) + "," +
             (gap < 0.0 ? "1" : "0") + "," + (sep < 0.0 ? "1" : "0") + "\n";
    }

  // (a) disks: type colour at low opacity, black ring; a red ring where it overlaps another disk.
  render::RenderScene disks = ctmat;
  disks.agents.clear();
  disks.tuples.clear();
  int marked = 0;
  for (std::size_t i = 0; i < ctmat.agents.size(); ++i) {
    const render::RenderAgent& a = ctmat.agents[i];
    const double r = types[a.type_index].bounding_radius;
    Rgba fill = ctmat.types[a.type_index].colour;
    fill.a = 0.35f;
    disks.overlay_disks.push_back({{a.centre, r}, fill, true});
  }
  for (std::size_t i = 0; i < ctmat.agents.size(); ++i) {
    const render::RenderAgent& a = ctmat.agents[i];
    const double r = types[a.type_index].bounding_radius;
    if (overlaps[i]) ++marked;
    disks.overlay_disks.push_back({{a.centre, r}, overlaps[i] ? kRed : kInk, false,
                                   overlaps[i] ? 2.5f : 1.5f});
    disks.overlay_lines.push_back({a.centre, a.nose, kInk, 1.5f});
  }
  for (const auto& [i, j] : disk_pairs) {
    // Mark each overlap at the middle of the lens: a red dot.
    const render::RenderAgent& a = ctmat.agents[i];
    const render::RenderAgent& b = ctmat.agents[j];
    const double ra = types[a.type_index].bounding_radius, rb = types[b.type_index].bounding_radius;
    const double d = norm(b.centre - a.centre);
    const Vec2 u = d > 1e-9 ? (b.centre - a.centre) * (1.0 / d) : Vec2{1, 0};
    const Vec2 mid = a.centre + u * (0.5 * (d + ra - rb));
    disks.overlay_points.push_back({mid, kRed, 3.5f});
  }
  char cap[160];
  std::snprintf(cap, sizeof cap, "(a) bounding disks: %zu overlapping pairs (%d of %zu disks, red)",
                disk_pairs.size(), marked, ctmat.agents.size());
  disks.caption = cap;
  std::snprintf(cap, sizeof cap, "(b) CTMAT: %d overlapping pairs, min separation %.2f m",
                ctmat_overlaps, min_sep < 1e299 ? min_sep : 0.0);
  ctmat.caption = cap;
  // (b) keeps faint rings of the overlapping disks, to show the CTMATs apart inside them.
  for (std::size_t i = 0; i < ctmat.agents.size(); ++i)
    if (overlaps[i])
      ctmat.overlay_disks.push_back({{ctmat.agents[i].centre, types[ctmat.agents[i].type_index].bounding_radius},
                                     rgb(0.85f, 0.1f, 0.1f, 0.45f), false, 1.0f});
  // Default view: the agents at that time (not their goals), so the crowd fills the panel.
  std::vector<Vec2> here;
  for (const Sample& s : run.steps[k]) here.push_back(s.c);
  const render::ViewRect view = viewOf(m, fig, ptr).value_or(fitPoints(here, 3.0));
  const render::Camera cam = render::Camera::fit(view, w, h);
  render::RenderStyle style;
  style.goals = false;
  const Image pa = cx.paint().paint(disks, cam, style);
  const Image pb = cx.paint().paint(ctmat, cam, style);
  std::string agents_csv = trajectoryRows(run, k, k, 1);
  cx.save(id, grid({pa, pb}, 2), {{"", csv}, {"-agents", agents_csv}},
          {{"scene", run.scene.path}, {"method", run.scene.method}, {"time", double(k) * run.dt()},
           {"disk_overlap_pairs", disk_pairs.size()}, {"ctmat_overlap_pairs", ctmat_overlaps},
           {"ctmat_min_separation_m", min_sep}});
}

// Fig. 3: the four agent representations with tyres and heading.
void figRepresentations(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const std::vector<std::string> names = strs(m, fig, ptr, "types");
  const auto [w, h] = sizeOf(m, fig, ptr, "1600x520");
  const double steer = degToRad(num(m, fig, ptr, "steer_deg", 0.0));
  const std::vector<AgentType> types = builtinTypes();
  std::vector<AgentType> shown;
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto it = std::find_if(types.begin(), types.end(), [&](const AgentType& t) { return t.name == names[i]; });
    if (it == types.end()) bad(m, ptr + "/types/" + std::to_string(i), "unknown type '" + names[i] + "'");
    shown.push_back(*it);
  }
  render::RenderScene rs;
  render::beginScene(rs, shown, {}, std::nullopt);
  std::string csv = "type,element,index,x,y,r_or_length,width,heading_deg\n";
  double x = 0.0;
  std::vector<Vec2> pts;
  const double gap = 1.6;
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const AgentType& t = shown[i];
    // Lay the shapes out left to right, each heading +x, body extents touching `gap` apart.
    const double len = t.length();
    const Vec2 centre{x + 0.5 * len, 0.0};
    x += len + gap;
    render::addAgent(rs, t, int(i), AgentId(i), centre, 0.0, std::nullopt, 0.0);
    const Pose pose{centre - t.footprintCentre(), 0.0};
    // The CTMAT's circles (thin rings) and medial-axis segments, so the representation reads.
    for (std::size_t c = 0; c < t.shape.circles.size(); ++c) {
      const Circle& cc = t.shape.circles[c];
      const Vec2 p = pose.apply(cc.c);
      std::vector<Vec2> ring;
      for (int s = 0; s <= 72; ++s)
        ring.push_back(p + Vec2{std::cos(s * kTwoPi / 72), std::sin(s * kTwoPi / 72)} * cc.r);
      render::addPolyline(rs, ring, rgb(0.1f, 0.1f, 0.3f, 0.6f), 1.0f, true);
      rs.overlay_points.push_back({p, rgb(0.1f, 0.1f, 0.3f), 2.0f});
      csv += t.name + ",circle," + std::to_string(c) + "," + fmt(cc.c.x) + "," + fmt(cc.c.y) + "," +
             fmt(cc.r) + ",,\n";
    }
    for (std::size_t e = 0; e < t.shape.edges.size(); ++e) {
      const auto& [ia, ib] = t.shape.edges[e];
      rs.overlay_lines_top.push_back({pose.apply(t.shape.circles[ia].c), pose.apply(t.shape.circles[ib].c),
                                      rgb(0.1f, 0.1f, 0.3f, 0.7f), 1.0f});
      csv += t.name + ",edge," + std::to_string(e) + "," + std::to_string(ia) + "," +
             std::to_string(ib) + ",,,\n";
    }
    render::addTyres(rs, t, centre, 0.0, steer, kTyre);
    const auto tyres = render::tyreLayout(t);
    for (std::size_t k = 0; k < tyres.size(); ++k)
      csv += t.name + ",tyre," + std::to_string(k) + "," + fmt(tyres[k].centre.x) + "," +
             fmt(tyres[k].centre.y) + "," + fmt(tyres[k].length) + "," + fmt(tyres[k].width) + "," +
             fmt(tyres[k].steered ? radToDeg(steer) : 0.0, 2) + "\n";
    // Heading: a black arrow ahead of the front (from the centre for the small walker).
    const double front = t.body_x_max - t.footprintCentre().x;
    const Vec2 from = centre + Vec2{t.motion == MotionModel::Car ? front + 0.1 : 0.0, 0.0};
    render::addArrow(rs, from, centre + Vec2{front + 0.8, 0.0}, kInk, 3.0f, 0.3, true);
    char label[96];
    if (t.motion == MotionModel::Car)
      std::snprintf(label, sizeof label, "%s  %.2f x %.2f m, L = %.2f m", t.name.c_str(), len, t.width,
                    t.wheelbase);
    else
      std::snprintf(label, sizeof label, "%s  %.2f x %.2f m", t.name.c_str(), len, t.width);
    rs.overlay_labels.push_back({{centre.x - 0.5 * len, -0.5 * std::max(t.width, 1.8) - 0.45}, label, kInk});
    pts.push_back({centre.x - 0.5 * len, -1.0});
    pts.push_back({centre.x + 0.5 * len + 0.6, 1.0});
  }
  rs.caption = "CTMAT (circles + tangent segments), tyres brown, heading black";
  render::ViewRect view = fitPoints(pts, 0.4);
  view.min.y -= 0.9;
  render::RenderStyle style;
  style.clock = false;
  style.legend = false;
  style.text_scale = std::max(1.f, std::round(static_cast<float>(h) / 150.f));
  style.goals = false;
  style.headings = false;
  style.outline_px = 2.0f;
  const Image img = cx.paint().paint(rs, render::Camera::fit(view, w, h, 24.0), style);
  cx.save(id, img, {{"", csv}}, {{"types", names}});
}

// Fig. 5: frames of one run at the listed times, with goal arrows.
void figSequence(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const std::vector<double> times = nums(m, fig, ptr, "times", 1, 12);
  const auto [w, h] = sizeOf(m, fig, ptr, "800x560");
  const int cols = std::max(1, static_cast<int>(num(m, fig, ptr, "columns", 2)));
  const double trails = num(m, fig, ptr, "trails", 0.0);
  SimRun& run = cx.run(pathOf(m, str(m, fig, ptr, "scene")), str(m, fig, ptr, "method", "autorvo"));
  std::vector<std::size_t> ks;
  for (double t : times) ks.push_back(run.stepAt(t));
  const render::ViewRect view = viewOf(m, fig, ptr).value_or(fitRun(run, ks));
  const render::Camera cam = render::Camera::fit(view, w, h);
  std::vector<Image> panels;
  std::string csv = "frame,t,id,type,x,y,heading,speed,steer\n";
  const char* letters = "abcdefghijkl";
  for (std::size_t i = 0; i < ks.size(); ++i) {
    render::RenderScene rs;
    beginFor(run, rs);
    frameAt(run, ks[i], trails, rs);
    char cap[64];
    std::snprintf(cap, sizeof cap, "(%c) t = %.0f s", letters[i], double(ks[i]) * run.dt());
    rs.caption = cap;
    panels.push_back(cx.paint().paint(rs, cam));
    const std::string rows = trajectoryRows(run, ks[i], ks[i], 1);
    csv += rows.substr(rows.find('\n') + 1);
  }
  cx.save(id, grid(panels, cols), {{"", csv}},
          {{"scene", run.scene.path}, {"method", run.scene.method}, {"times", times},
           {"metrics", run.metrics}});
}

// Fig. 6: AutoRVO, CND and ORCA paths over one window, with the real tracks when given.
void figTrajectories(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const auto [w, h] = sizeOf(m, fig, ptr, "1200x900");
  const std::vector<std::string> methods = strs(m, fig, ptr, "methods");
  std::string scene_path;
  std::string source = "synthetic";
  // Real tracks by id: frame -> position, over the window.
  std::map<AgentId, std::vector<Vec2>> real;
  json facts;
  if (fig.contains("real") && !cx.data_root.empty()) {
    const json& r = fig["real"];
    const std::string rp = ptr + "/real";
    const std::string dataset = str(m, r, rp, "dataset");
    if (dataset == "dut") bad(m, rp + "/dataset", "dut/ is held out for evaluation: use sdd or citr");
    const std::string src = (fs::path(cx.data_root) / str(m, r, rp, "src")).lexically_normal().string();
    if (fs::exists(src)) {
      ImportOptions io;
      io.clip = str(m, r, rp, "clip", "");
      const ImportedTracks tracks = importDataset(dataset, src, io);
      WindowOptions wo;
      wo.start = static_cast<std::int64_t>(num(m, r, rp, "start"));
      wo.frames = static_cast<int>(num(m, r, rp, "frames", 50));
      wo.goal_after = static_cast<int>(num(m, r, rp, "goal_after", 100));
      wo.history_seconds = num(m, r, rp, "history", 2.0);
      wo.name = id + "-" + dataset;
      const SceneWindow win = sceneFromTracks(tracks.tracks, &tracks.meta, wo, builtinTypes(), src);
      fs::create_directories(cx.out);
      scene_path = (cx.out / (id + "-window.json")).string();
      writeFileAtomic(scene_path, sceneToJson(win.scene));
      std::set<AgentId> in_scene;
      for (const AgentDef& a : win.scene.agents) in_scene.insert(a.id);
      for (const Track& t : tracks.tracks) {
        if (!in_scene.count(t.id)) continue;
        for (const TrackSample& s : t.samples)
          if (s.frame >= wo.start && s.frame <= win.last_frame) real[t.id].push_back(s.position);
      }
      source = dataset + " " + tracks.meta.clip + " frames " + std::to_string(wo.start) + "-" +
               std::to_string(win.last_frame);
      facts["citation"] = tracks.meta.citation;
      facts["license"] = tracks.meta.license;
      facts["window_scene"] = scene_path;
    } else if (!cx.quiet) {
      std::printf("%s: real data %s not found; using the fallback scene\n", id.c_str(), src.c_str());
    }
  }
  if (scene_path.empty()) scene_path = pathOf(m, str(m, fig, ptr, "fallback_scene"));

  // Paper Fig. 6: real green, AutoRVO yellow, CND purple, ORCA orange; red start points.
  const std::map<std::string, Rgba> colours{{"autorvo", rgb(0.95f, 0.78f, 0.0f)},
                                            {"cnd", rgb(0.55f, 0.2f, 0.75f)},
                                            {"orca", rgb(1.0f, 0.5f, 0.0f)}};
  const std::map<std::string, std::string> labels{{"autorvo", "AutoRVO"}, {"cnd", "CND"}, {"orca", "ORCA"}};
  const Rgba real_green = rgb(0.1f, 0.65f, 0.2f);

  std::string csv = "source,id,type,frame,t,x,y\n";
  render::RenderScene rs;
  std::vector<Vec2> pts;
  SimRun* first = nullptr;
  json per_method = json::object();
  std::map<std::string, std::vector<std::vector<Vec2>>> method_lines;
  for (const std::string& method : methods) {
    SimRun& run = cx.run(scene_path, method);
    if (!first) {
      first = &run;
      beginFor(run, rs);
      rs.bounds.reset();
      // Agents at the start, pale, for context.
      frameAt(run, 0, 0.0, rs);
      for (auto& t : rs.types) t.colour = lighter(t.colour, 0.55f);
    }
    const Rgba col = colours.count(method) ? colours.at(method) : rgb(0.3f, 0.3f, 0.3f);
    std::map<AgentId, std::vector<Vec2>> paths;
    for (std::size_t k = 0; k < run.steps.size(); ++k)
      for (const Sample& s : run.steps[k]) {
        paths[s.id].push_back(s.c);
        csv += method + "," + std::to_string(s.id) + "," + run.world->types()[s.type].name + "," +
               std::to_string(k) + "," + fmt(double(k) * run.dt()) + "," + fmt(s.c.x) + "," +
               fmt(s.c.y) + "\n";
      }
    for (const auto& [aid, p] : paths) {
      method_lines[method].push_back(p);
      pts.insert(pts.end(), p.begin(), p.end());
    }
    rs.types.push_back({labels.count(method) ? labels.at(method) : method, col});
    rs.type_present.push_back(true);
    per_method[method] = run.metrics;
  }
  if (!real.empty()) {
    for (const auto& [aid, p] : real) {
      render::addPolyline(rs, p, real_green, 4.0f, true);
      pts.insert(pts.end(), p.begin(), p.end());
      for (std::size_t k = 0; k < p.size(); ++k)
        csv += "real," + std::to_string(aid) + ",," + std::to_string(k) + "," +
               fmt(double(k) * first->dt()) + "," + fmt(p[k].x) + "," + fmt(p[k].y) + "\n";
    }
    rs.types.push_back({"real tracks", real_green});
    rs.type_present.push_back(true);
  }
  // Simulated paths over the real ones, in reverse manifest order (the first method on top).
  for (auto it = methods.rbegin(); it != methods.rend(); ++it) {
    const Rgba col = colours.count(*it) ? colours.at(*it) : rgb(0.3f, 0.3f, 0.3f);
    for (const auto& p : method_lines[*it]) render::addPolyline(rs, p, col, 2.0f, true);
  }
  for (const Sample& s : first->steps.front()) {
    rs.overlay_points.push_back({s.c, kRed, 3.0f});
    pts.push_back(s.c);
  }
  rs.time = double(first->steps.size() - 1) * first->dt();
  rs.caption = source;
  const render::ViewRect view = viewOf(m, fig, ptr).value_or(fitPoints(pts, 3.0));
  render::RenderStyle style;
  style.goals = false;
  style.headings = false;
  const Image img = cx.paint().paint(rs, render::Camera::fit(view, w, h), style);
  facts["source"] = source;
  facts["scene"] = scene_path;
  facts["methods"] = per_method;
  cx.save(id, img, {{"", csv}}, facts);
}

// Fig. 4: fan spaces, free space and d° for one agent (each case a scene; agent by id).
void figFans(Context& cx, const json& fig, const std::string& ptr, const std::string& id) {
  const Manifest& m = *cx.manifest;
  const auto [w, h] = sizeOf(m, fig, ptr, "800x800");
  const json& cases = member(m, fig, ptr, "cases");
  if (!cases.is_array() || cases.empty()) bad(m, ptr + "/cases", "expected a non-empty array");
  std::vector<Image> panels;
  std::string csv = "case,item,index,lo_deg,hi_deg,width_m,free,chosen\n";
  json facts = json::array();
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const std::string cp = ptr + "/cases/" + std::to_string(ci);
    const json& c = cases[ci];
    const Scene scene = loadScene(pathOf(m, str(m, c, cp, "scene")), builtinTypes());
    const AgentId agent = static_cast<AgentId>(num(m, c, cp, "agent", 0));
    World world = makeWorld(scene, 1);
    std::unique_ptr<Method> method = makeMethod("autorvo");
    const Snapshot snap = world.snapshot();
    method->prepare(snap);
    std::size_t idx = world.agents().size();
    for (std::size_t i = 0; i < world.agents().size(); ++i)
      if (world.agents()[i].id == agent) idx = i;
    if (idx == world.agents().size()) bad(m, cp + "/agent", "no agent with this id in the scene");
    Inspection ins;
    method->decide(snap, idx, &ins);

    render::RenderScene rs;
    render::beginScene(rs, world.types(), world.obstacles(),
                       render::ViewRect{scene.bounds_min, scene.bounds_max});
    rs.clearFrame();
    for (const Agent& a : world.agents()) {
      const AgentType& t = world.types()[a.type_index];
      render::addAgent(rs, t, a.type_index, a.id, footprintCentreOf(t, a.state), a.state.theta,
                       a.id == agent ? std::optional<Vec2>(a.goal) : std::nullopt, a.goal_tolerance);
    }
    const FanFrame& f = ins.fan;
    const double R = f.range;
    auto dir = [&](double world_angle) { return Vec2{std::cos(world_angle), std::sin(world_angle)}; };
    // Fan spaces: green, the free ones yellow (paper Fig. 4); occluded angles stay blank.
    const Rgba fan_green = rgb(0.35f, 0.8f, 0.35f, 0.45f), fan_yellow = rgb(1.0f, 0.85f, 0.1f, 0.6f);
    for (std::size_t g = 0; g < ins.gaps.size(); ++g) {
      const FanGap& gap = ins.gaps[g];
      render::OverlayPolygon poly;
      poly.colour = gap.free ? fan_yellow : fan_green;
      poly.vertices.push_back(f.apex);
      const int n = std::max(2, static_cast<int>(std::ceil((gap.hi - gap.lo) / 0.03)));
      for (int s = 0; s <= n; ++s)
        poly.vertices.push_back(f.apex + dir(f.heading + gap.lo + (gap.hi - gap.lo) * s / n) * R);
      rs.overlay_polygons.push_back(poly);
      rs.overlay_lines.push_back({f.apex, f.apex + dir(f.heading + gap.lo) * R, rgb(0.3f, 0.3f, 0.3f, 0.6f), 1.0f});
      rs.overlay_lines.push_back({f.apex, f.apex + dir(f.heading + gap.hi) * R, rgb(0.3f, 0.3f, 0.3f, 0.6f), 1.0f});
      if (!gap.lo_limit) rs.overlay_points.push_back({gap.lo_point, kInk, 3.0f});
      if (!gap.hi_limit) rs.overlay_points.push_back({gap.hi_point, kInk, 3.0f});
      csv += std::to_string(ci) + ",gap," + std::to_string(g) + "," + fmt(radToDeg(gap.lo), 2) + "," +
             fmt(radToDeg(gap.hi), 2) + "," + fmt(gap.width, 3) + "," + (gap.free ? "1" : "0") + "," +
             (int(g) == ins.chosen_gap ? "1" : "0") + "\n";
    }
    // The fan's outer arc.
    {
      std::vector<Vec2> arc;
      for (int s = 0; s <= 60; ++s) arc.push_back(f.apex + dir(f.heading - f.span + 2 * f.span * s / 60.0) * R);
      render::addPolyline(rs, arc, rgb(0.3f, 0.3f, 0.3f, 0.6f), 1.0f);
    }
    for (std::size_t o = 0; o < ins.occlusions.size(); ++o)
      csv += std::to_string(ci) + ",occlusion," + std::to_string(o) + "," +
             fmt(radToDeg(ins.occlusions[o].lo), 2) + "," + fmt(radToDeg(ins.occlusions[o].hi), 2) + ",,,\n";
    // The decision's neighbours and sampled candidates (coloured by cost, the chosen one ringed)
    // from the shared inspection overlay; fans and arrows in the paper's colours are ours.
    {
      InspectionOverlayOptions o;
      o.fans = false;
      o.directions = false;
      o.neighbours = true;
      o.samples = true;
      o.chosen = true;
      addInspectionOverlay(ins, snap, o, rs);
    }
    // Arrows: a (heading) black, h (goal direction) red, d° (preferred) green.
    const double L = 0.75 * R;
    const Rgba d_green = rgb(0.0f, 0.55f, 0.15f);
    render::addArrow(rs, f.apex, f.apex + dir(f.heading) * L, kInk, 3.0f, 0.7, true);
    render::addArrow(rs, f.apex, f.apex + dir(ins.goal_direction) * (0.9 * L), kRed, 3.0f, 0.7, true);
    render::addArrow(rs, f.apex, f.apex + dir(ins.preferred_direction) * (1.05 * L), d_green, 3.0f, 0.7, true);
    const float lscale = std::max(2.f, std::round(static_cast<float>(h) / 260.f));
    rs.overlay_labels.push_back({f.apex + dir(f.heading) * (L + 0.3), "a", kInk, lscale});
    rs.overlay_labels.push_back({f.apex + dir(ins.goal_direction) * (0.9 * L + 0.3) + Vec2{0.0, 0.5}, "h", kRed, lscale});
    rs.overlay_labels.push_back({f.apex + dir(ins.preferred_direction) * (1.05 * L + 0.3), "d0", d_green, lscale});
    csv += std::to_string(ci) + ",heading_a,," + fmt(0.0, 2) + ",,,,\n";
    csv += std::to_string(ci) + ",goal_h,," + fmt(radToDeg(wrapAngle(ins.goal_direction - f.heading)), 2) +
           ",,," + (ins.goal_free_now ? "1" : "0") + ",\n";
    csv += std::to_string(ci) + ",preferred_d0,," +
           fmt(radToDeg(wrapAngle(ins.preferred_direction - f.heading)), 2) + ",,,," +
           (ins.detour ? "1" : "0") + "\n";
    char cap[128];
    std::snprintf(cap, sizeof cap, "%s: h %s, d0 %s", str(m, c, cp, "label", "").c_str(),
                  ins.goal_free_now ? "free" : "blocked", ins.detour ? "detours" : "= h");
    rs.caption = cap;
    std::vector<Vec2> pts{f.apex + Vec2{-6.0, 0.0}};
    for (int s = 0; s <= 8; ++s) pts.push_back(f.apex + dir(f.heading - f.span + 2 * f.span * s / 8.0) * R);
    for (const render::RenderAgent& a : rs.agents) pts.push_back(a.centre);
    const render::ViewRect view = viewOf(m, c, cp).value_or(fitPoints(pts, 2.5));
    render::RenderStyle style;
    style.clock = false;
    style.goals = false;
    panels.push_back(cx.paint().paint(rs, render::Camera::fit(view, w, h), style));
    facts.push_back({{"scene", scene.path}, {"agent", agent}, {"goal_free", ins.goal_free_now},
                     {"detour", ins.detour}, {"gaps", ins.gaps.size()},
                     {"free_width_m", ins.free_width}, {"candidates", ins.candidates.size()},
                     {"feasible", ins.feasible_count}});
    if (c.contains("expect_detour") && c["expect_detour"].is_boolean() &&
        c["expect_detour"].get<bool>() != ins.detour)
      std::fprintf(stderr, "autorvo: warning: %s case %zu: expected detour = %s, AutoRVO gives %s\n",
                   id.c_str(), ci, c["expect_detour"].get<bool>() ? "true" : "false",
                   ins.detour ? "true" : "false");
  }
  cx.save(id, grid(panels, static_cast<int>(panels.size())), {{"", csv}}, {{"cases", facts}});
}

}  // namespace

int FigureCommands::dispatch() const {
  if (!cmd || !*cmd) return -1;
  Manifest m;
  m.path = opt.manifest;
  m.dir = fs::path(opt.manifest).parent_path();
  try {
    m.doc = json::parse(readFile(opt.manifest));
  } catch (const json::parse_error& e) {
    InputError err;
    err.file = opt.manifest;
    err.message = std::string("not valid JSON: ") + e.what();
    throw InputErrors({err});
  }
  if (!m.doc.is_object() || m.doc.value("format", "") != "autorvo-figures")
    bad(m, "/format", "expected \"autorvo-figures\"");
  const json& figs = member(m, m.doc, "", "figures");
  if (!figs.is_array()) bad(m, "/figures", "expected an array");

  std::set<std::string> only;
  {
    std::stringstream ss(opt.only);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) only.insert(item);
  }
  std::set<std::string> known;
  for (std::size_t i = 0; i < figs.size(); ++i) known.insert(str(m, figs[i], "/figures/" + std::to_string(i), "id"));
  for (const std::string& o : only)
    if (!known.count(o)) throw UsageError("--only: no figure '" + o + "' in " + opt.manifest);

  if (opt.list) {
    for (std::size_t i = 0; i < figs.size(); ++i)
      std::printf("%-6s %-16s %s\n", figs[i].value("id", "").c_str(), figs[i].value("kind", "").c_str(),
                  figs[i].value("title", "").c_str());
    return kOk;
  }

  Context cx;
  cx.manifest = &m;
  cx.out = opt.out;
  cx.threads = opt.threads > 0 ? opt.threads : 1;
  cx.quiet = opt.quiet;
  cx.data_root = !opt.data.empty() ? opt.data
                 : m.doc.contains("data_root") ? pathOf(m, str(m, m.doc, "", "data_root"))
                                               : std::string();
  // Longest time each (scene, method) is needed, so figures share one simulation.
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const json& f = figs[i];
    if (!only.empty() && !only.count(f.value("id", ""))) continue;
    const bool whole = f.value("kind", json()) == "trajectories";  // runs the scene's duration
    for (const char* sk : {"scene", "fallback_scene"}) {
      if (!f.contains(sk) || !f[sk].is_string()) continue;
      std::vector<std::string> methods{"autorvo"};
      if (f.contains("method") && f["method"].is_string()) methods = {f["method"].get<std::string>()};
      if (f.contains("methods") && f["methods"].is_array()) {
        methods.clear();
        for (const json& v : f["methods"])
          if (v.is_string()) methods.push_back(v.get<std::string>());
      }
      double t = f.contains("time") && f["time"].is_number() ? f["time"].get<double>() : 0.0;
      if (f.contains("times") && f["times"].is_array())
        for (const json& v : f["times"])
          if (v.is_number()) t = std::max(t, v.get<double>());
      if (whole) t = std::numeric_limits<double>::infinity();
      for (const std::string& meth : methods) {
        const std::string k = Context::key(pathOf(m, f[sk].get<std::string>()), meth);
        cx.need[k] = std::max(cx.need.count(k) ? cx.need[k] : 0.0, t + 1e-9);
      }
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const std::string ptr = "/figures/" + std::to_string(i);
    const json& f = figs[i];
    const std::string id = str(m, f, ptr, "id");
    if (!only.empty() && !only.count(id)) continue;
    const std::string kind = str(m, f, ptr, "kind");
    if (kind == "snapshot") figSnapshot(cx, f, ptr, id);
    else if (kind == "disks-vs-ctmat") figDisks(cx, f, ptr, id);
    else if (kind == "representations") figRepresentations(cx, f, ptr, id);
    else if (kind == "fan-spaces") figFans(cx, f, ptr, id);
    else if (kind == "sequence") figSequence(cx, f, ptr, id);
    else if (kind == "trajectories") figTrajectories(cx, f, ptr, id);
    else if (kind == "timing") {
      if (!opt.quiet) std::printf("%s: timing plot, made by scripts/figures (matplotlib)\n", id.c_str());
    } else
      bad(m, ptr + "/kind",
          "unknown kind '" + kind + "' (expected snapshot, disks-vs-ctmat, representations, "
          "fan-spaces, sequence, trajectories or timing)");
  }
  json summary{{"manifest", opt.manifest},
               {"version", buildVersion()},
               {"build_type", buildType()},
               {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
               {"figures", cx.summary}};
  fs::create_directories(cx.out);
  writeFileAtomic((cx.out / "figures.json").string(), summary.dump(2) + "\n");
  return kOk;
}

#endif  // AUTORVO_HAVE_RENDERER

}  // namespace arvo::cli
