// `autorvo render` (re-render a recorded run), `autorvo bench-render` (frames per second) and
// `autorvo gl-info`, plus the frame options shared with `autorvo run`.
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "headless/cli.hpp"

#ifdef AUTORVO_HAVE_RENDERER
#include "engine/data/gzip.hpp"
#include "engine/core/io.hpp"
#include "engine/render/renderer.hpp"
#include "engine/data/trajectory_csv.hpp"
#include "headless/frames.hpp"
#include "headless/osmesa_context.hpp"
#endif

namespace fs = std::filesystem;

namespace arvo::cli {

void addFrameOptions(CLI::App* cmd, FrameOptions& o) {
  cmd->add_option("--frames", o.frames_dir, "render PNG frames (off-screen, OSMesa) to DIR/frame_%06d.png");
  cmd->add_option("--frame-every", o.frame_every, "render every K-th step")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--size", o.size, "frame size WxH in pixels")->capture_default_str();
  cmd->add_option("--view", o.view,
                  "world rectangle x0,y0,x1,y1 (m), or 'scene' for the scene bounds; default: fit "
                  "the agents' start positions and goals");
  cmd->add_option("--trails", o.trails, "draw the last SECONDS of every agent's path (0 = none)")
      ->capture_default_str();
  cmd->add_option("--video", o.video, "also encode FILE.mp4 (needs ffmpeg on PATH)");
  cmd->add_option("--overlay", o.overlay,
                  "comma list of overlays: disks (bounding disks), links (neighbour links), ids, "
                  "fans, samples");
}

#ifdef AUTORVO_HAVE_RENDERER

namespace {

int renderRun(const RenderCommands::Render& opt) {
  const fs::path run_dir = opt.run_dir;
  const fs::path run_json = run_dir / "run.json";
  // trajectories.csv, or trajectories.csv.gz of `run --compress`.
  const fs::path csv_path = existingPlainOrGz((run_dir / "trajectories.csv").string());
  if (!opt.frames.enabled())
    throw UsageError("render needs --frames DIR and/or --video FILE");
  const FrameSettings settings = parseFrameOptions(opt.frames);
  if (settings.overlays.fans || settings.overlays.samples)
    std::cerr << "autorvo: note: --overlay fans/samples need the live decisions and are drawn by "
                 "`autorvo run --frames` only; a re-render from the CSV skips them\n";

  nlohmann::json run;
  try {
    run = nlohmann::json::parse(readFile(run_json.string()));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(run_json.string() + ": not valid JSON: " + e.what());
  }
  std::vector<AgentType> base;
  const Scene scene = loadRecordedScene(run, run_json.string(), opt.run_dir, base);
  // The world is only built for its types, goals and obstacles: nothing is simulated.
  const World world = makeWorld(scene, 1);
  const double dt = run.value("dt", scene.dt);

  const std::vector<TrajectoryRow> rows = loadTrajectoryCsv(csv_path.string());
  std::int64_t expected = 0;
  {
    std::int64_t last = -1;
    for (const TrajectoryRow& r : rows) {
      if (r.frame != last && r.frame % settings.frame_every == 0) ++expected;
      last = r.frame;
    }
  }
  if (expected == 0)
    throw std::runtime_error(csv_path.string() + " has no step that is a multiple of --frame-every " +
                             std::to_string(settings.frame_every));

  struct GoalInfo {
    Vec2 goal;
    double tolerance;
  };
  std::map<AgentId, GoalInfo> goals;
  for (const Agent& a : world.agents()) goals[a.id] = {a.goal, a.goal_tolerance};

  const bool progress = !opt.quiet && isatty(STDERR_FILENO);
  FrameSession session(settings, cameraFor(settings, world, scene),
                       1.0 / (dt * settings.frame_every), expected, progress);
  render::RenderScene rs;
  render::beginScene(rs, world.types(), world.obstacles(),
                     render::ViewRect{scene.bounds_min, scene.bounds_max});
  rs.caption = run.value("scene_name", scene.name) + " / " + run.value("method", scene.method);
  render::TrailHistory trails(settings.trails);

  std::map<std::string, int> unknown_types;
  std::size_t i = 0;
  while (i < rows.size()) {
    std::size_t j = i;
    while (j < rows.size() && rows[j].frame == rows[i].frame) ++j;
    const double t = rows[i].t;
    if (settings.trails > 0.0) {
      for (std::size_t k = i; k < j; ++k) {
        const int ti = world.typeIndex(rows[k].type);
        if (ti >= 0) trails.add(rows[k].id, ti, rows[k].t, {rows[k].x, rows[k].y});
      }
      trails.prune(t);
    }
    if (rows[i].frame % settings.frame_every == 0) {
      rs.clearFrame();
      rs.time = t;
      for (std::size_t k = i; k < j; ++k) {
        const TrajectoryRow& r = rows[k];
        const int ti = world.typeIndex(r.type);
        if (ti < 0) {
          ++unknown_types[r.type];
          continue;
        }
        std::optional<Vec2> goal;
        double tol = 0.0;
        if (auto it = goals.find(r.id); it != goals.end()) {
          goal = it->second.goal;
          tol = it->second.tolerance;
        }
        render::addAgent(rs, world.types()[ti], ti, r.id, {r.x, r.y}, r.heading, goal, tol);
      }
      trails.appendTo(t, rs);
      render::addAgentOverlays(rs, world.types(), settings.overlays);
      session.renderFrame(rs);
    }
    i = j;
  }
  session.finish();
  for (const auto& [type, n] : unknown_types)
    std::cerr << "autorvo: warning: " << n << " rows of unknown type '" << type
              << "' were not drawn\n";
  if (!opt.quiet) {
    const double el = session.wallSeconds();
    std::printf("%s: %lld frames (%dx%d) in %.2f s (%.1f frames/s)\n", csv_path.string().c_str(),
                static_cast<long long>(session.framesRendered()), settings.width, settings.height,
                el, el > 0 ? session.framesRendered() / el : 0.0);
    if (!session.settings().frames_dir.empty())
      std::printf("  frames: %s/frame_%%06d.png\n", session.settings().frames_dir.c_str());
    if (!session.settings().video.empty())
      std::printf("  video: %s\n", session.settings().video.c_str());
  }
  return kOk;
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Synthetic traffic for the benchmark: agents of the four built-in types on a jittered grid,
/// each driving along its own circle (deterministic, no simulation cost).
struct BenchAgent {
  int type_index;
  Vec2 pivot;
  double radius, phase, omega;
};

int benchRender(const RenderCommands::Bench& opt) {
  int width = 0, height = 0;
  if (std::string e = render::parseImageSize(opt.size, width, height); !e.empty()) throw UsageError(e);
  if (opt.frames < 2) throw UsageError("--frames expects at least 2");
  const std::vector<AgentType> types = builtinTypes();
  std::vector<int> cycle;
  for (const char* name : {"car", "tricycle", "bicycle", "pedestrian"})
    for (std::size_t i = 0; i < types.size(); ++i)
      if (types[i].name == name) cycle.push_back(static_cast<int>(i));
  if (cycle.empty()) throw std::runtime_error("no built-in agent types");

  const bool keep = !opt.out_dir.empty();
  const fs::path base = keep ? fs::path(opt.out_dir)
                             : fs::temp_directory_path() / ("autorvo-bench-" + std::to_string(::getpid()));
  const double dt = 1.0 / 30.0;
  std::printf("bench-render: %dx%d, %d frames per case, trails %.1f s, %s, %u hardware threads\n",
              width, height, opt.frames, opt.trails,
              opt.no_png ? "no PNG (render + read-back only)" : "PNG writing included",
              std::max(1u, std::thread::hardware_concurrency()));
  for (int n : opt.agents) {
    if (n < 1) throw UsageError("--agents expects positive counts");
    // Spacing 7 m: a dense mixed crowd at the scale the fitted camera shows.
    const int cols = static_cast<int>(std::ceil(std::sqrt(n * 16.0 / 9.0)));
    const double spacing = 7.0;
    std::vector<BenchAgent> agents;
    for (int i = 0; i < n; ++i) {
      const int r = i / cols, c = i % cols;
      const double jitter = 0.37 * std::sin(1.7 * i) * spacing * 0.3;
      agents.push_back({cycle[i % cycle.size()], {c * spacing + jitter, r * spacing - jitter},
                        1.5 + 0.5 * std::cos(0.9 * i), 0.3 * i, (i % 2 ? 1.0 : -1.0) * (0.5 + 0.1 * (i % 5))});
    }
    const int rows = (n + cols - 1) / cols;
    const render::ViewRect view{{-spacing, -spacing},
                                {cols * spacing, std::max(rows, 1) * spacing}};
    FrameSettings settings;
    settings.frames_dir = opt.no_png ? "" : (base / ("agents-" + std::to_string(n))).string();
    settings.width = width;
    settings.height = height;
    settings.trails = opt.trails;
    const render::Camera camera = render::Camera::fit(view, width, height);

    render::RenderScene rs;
    render::beginScene(rs, types, {}, view);
    rs.caption = "bench-render / " + std::to_string(n) + " agents";
    render::TrailHistory trails(opt.trails);
    auto buildAt = [&](int frame) {
      const double t = frame * dt;
      rs.clearFrame();
      rs.time = t;
      for (std::size_t i = 0; i < agents.size(); ++i) {
        const BenchAgent& a = agents[i];
        const double ang = a.phase + a.omega * t;
        const Vec2 p = a.pivot + Vec2{std::cos(ang), std::sin(ang)} * a.radius;
        const double heading = ang + (a.omega > 0 ? 0.5 : -0.5) * kPi;
        trails.add(static_cast<AgentId>(i), a.type_index, t, p);
        render::addAgent(rs, types[a.type_index], a.type_index, static_cast<AgentId>(i), p, heading,
                         a.pivot + Vec2{20.0, 5.0}, 1.0);
      }
      trails.prune(t);
      trails.appendTo(t, rs);
    };
    // Fill the trails first so every timed frame draws full-length trails.
    const int prefill = static_cast<int>(std::ceil(opt.trails / dt));
    for (int f = 0; f < prefill; ++f) buildAt(f);
    const bool progress = isatty(STDERR_FILENO);
    FrameSession session(settings, camera, 30.0, opt.frames, progress);
    buildAt(prefill);
    session.renderFrame(rs);  // first frame of this context: shader JIT, not timed
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = processCpuSeconds();
    const double render0 = session.renderSeconds();
    for (int f = 1; f < opt.frames; ++f) {
      buildAt(prefill + f);
      session.renderFrame(rs);
    }
    session.finish();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double fps = (opt.frames - 1) / el;
    const double cpu = processCpuSeconds() - cpu0;
    // PNG time of the untimed first frame is included: one frame in opt.frames.
    std::printf("  %5d agents: %d frames in %.2f s = %.1f frames/s (%.1f ms/frame wall; per frame: "
                "draw + read-back %.1f ms wall, PNG encoding %.1f ms CPU, whole process %.1f ms CPU)\n",
                n, opt.frames - 1, el, fps, 1000.0 / fps,
                1000.0 * (session.renderSeconds() - render0) / (opt.frames - 1),
                1000.0 * session.pngSeconds() / opt.frames, 1000.0 * cpu / (opt.frames - 1));
    if (keep && !settings.frames_dir.empty()) std::printf("         frames in %s\n", settings.frames_dir.c_str());
    std::fflush(stdout);
    if (!keep && !settings.frames_dir.empty()) {
      std::error_code ec;
      fs::remove_all(settings.frames_dir, ec);
    }
  }
  if (!keep) {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
  return kOk;
}

int glInfo() {
  std::string error;
  auto ctx = OsmesaContext::create(64, 64, &error);
  if (!ctx) {
    std::cerr << "autorvo: cannot create an off-screen OpenGL context: " << error << "\n";
    return kRuntimeFailure;
  }
  std::printf("GL_VERSION  %s\nGL_RENDERER %s\n", render::Renderer::glVersion().c_str(),
              render::Renderer::glRenderer().c_str());
  render::Renderer renderer;
  if (!renderer.init(&error)) {
    std::cerr << "autorvo: renderer set-up failed: " << error << "\n";
    return kRuntimeFailure;
  }
  renderer.shutdown();
  std::printf("renderer    ok (OpenGL 3.3 core shaders compiled)\n");
  return kOk;
}

}  // namespace

#endif  // AUTORVO_HAVE_RENDERER

void RenderCommands::add(CLI::App& app) {
  render_cmd = app.add_subcommand(
      "render", "re-render a recorded run (RUN_DIR/trajectories.csv + run.json) without simulating");
  render_cmd->add_option("run_dir", render.run_dir, "folder written by `autorvo run`")->required();
  addFrameOptions(render_cmd, render.frames);
  render_cmd->add_flag("--quiet,-q", render.quiet, "print nothing but errors");

  bench_cmd = app.add_subcommand(
      "bench-render", "measure off-screen frames per second (synthetic traffic, PNG writing included)");
  bench_cmd->add_option("--agents", bench.agents, "agent counts to measure")->capture_default_str();
  bench_cmd->add_option("--frames", bench.frames, "frames per agent count")->capture_default_str();
  bench_cmd->add_option("--size", bench.size, "frame size WxH")->capture_default_str();
  bench_cmd->add_option("--trails", bench.trails, "trail length (s)")->capture_default_str();
  bench_cmd->add_option("--out", bench.out_dir, "keep the PNGs in this folder (default: a temporary one)");
  bench_cmd->add_flag("--no-png", bench.no_png, "render and read back only, write nothing");

  info_cmd = app.add_subcommand("gl-info", "create an off-screen OpenGL context and print its version");
}

int RenderCommands::dispatch() const {
  const bool any = (render_cmd && *render_cmd) || (bench_cmd && *bench_cmd) || (info_cmd && *info_cmd);
  if (!any) return -1;
#ifdef AUTORVO_HAVE_RENDERER
  if (*render_cmd) return renderRun(render);
  if (*bench_cmd) return benchRender(bench);
  return glInfo();
#else
  std::cerr << "autorvo: this autorvo was built without the renderer (AUTORVO_BUILD_RENDERER=OFF)\n";
  return kRuntimeFailure;
#endif
}

}  // namespace arvo::cli
