#include "headless/frames.hpp"

#include <stdexcept>

#ifdef AUTORVO_HAVE_RENDERER

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include <stb_image_write.h>

#include "engine/core/io.hpp"
#include "engine/core/kinematics.hpp"
#include "autorvo/inspection_overlay.hpp"
#include "autorvo/registry.hpp"
#include "engine/render/renderer.hpp"
#include "headless/osmesa_context.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

// ---------------------------------------------------------------------------------------------
// FrameWriter

namespace {
/// Where ffmpeg writes the video until it is complete: a hidden name in the same directory.
std::string videoTempPath(const std::string& video) {
  const fs::path p(video);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
}

/// CPU time of the calling thread (s): PNG cost without the waiting a busy machine adds.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

std::string findFfmpeg() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string dirs = path;
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    std::string dir = dirs.substr(start, end - start);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

std::string FrameWriter::framePath(const std::string& dir, std::int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(index));
  return (fs::path(dir) / name).string();
}

FrameWriter::FrameWriter(int width, int height, const std::string& dir, const std::string& video,
                         double fps, int threads)
    : width_(width), height_(height), dir_(dir), video_(video) {
  if (!dir_.empty()) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) throw std::runtime_error("cannot create the frames folder '" + dir_ + "': " + ec.message());
  }
  // Filter 0 (none) halves stb's PNG encoding time (build-stack.md §4); level 4 saves another
  // ~20 % on these mostly flat images at the same file size (measured, docs/rendering.md).
  stbi_write_force_png_filter = 0;
  stbi_write_png_compression_level = 4;

  if (!video_.empty()) {
    const std::string ffmpeg = findFfmpeg();
    if (ffmpeg.empty())
      throw std::runtime_error("--video needs ffmpeg, which is not installed (Debian: apt-get "
                               "install ffmpeg)");
    if (!fs::path(video_).parent_path().empty()) {
      std::error_code ec;
      fs::create_directories(fs::path(video_).parent_path(), ec);
    }
    // Started before any worker thread exists (fork in a single-threaded state).
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    char size[32], rate[32];
    std::snprintf(size, sizeof size, "%dx%d", width, height);
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-y",
                                     "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size,
                                     "-framerate", rate, "-i", "-",
                                     // GL rows are bottom-up; x264 needs even sides.
                                     "-vf", "vflip,pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                     "-c:v", "libx264", "-pix_fmt", "yuv420p",
                                     "-movflags", "+faststart", "-f", "mp4", videoTempPath(video_)};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      ::dup2(fds[0], STDIN_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[0]);
    ffmpeg_pid_ = pid;
    ffmpeg_ = ::fdopen(fds[1], "wb");
    // A dying ffmpeg must not kill us with SIGPIPE: the write error is reported instead.
    ::signal(SIGPIPE, SIG_IGN);
  }

  const int n_workers = dir_.empty() ? 0 : std::max(1, threads);
  const int n_buffers = n_workers + 2;
  for (int i = 0; i < n_buffers; ++i) {
    pool_.push_back(std::make_unique<std::vector<std::uint8_t>>(
        static_cast<std::size_t>(width) * height * 4));
    free_.push_back(pool_.back().get());
    jobs_.push_back(std::make_unique<Job>());
  }
  for (int i = 0; i < n_workers; ++i) workers_.emplace_back([this] { pngWorker(); });
  if (ffmpeg_) video_thread_ = std::thread([this] { videoWorker(); });
}

FrameWriter::~FrameWriter() {
  try {
    finish();
  } catch (const std::exception&) {
    // Destructors must not throw; finish() callers see the error.
  }
}

std::vector<std::uint8_t>* FrameWriter::acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_free_.wait(lock, [this] { return !free_.empty(); });
  std::vector<std::uint8_t>* b = free_.back();
  free_.pop_back();
  return b;
}

void FrameWriter::submit(std::vector<std::uint8_t>* buffer, std::int64_t index) {
  std::unique_lock<std::mutex> lock(mutex_);
  // One job slot per buffer: the slot of the same pool position.
  std::size_t slot = 0;
  while (pool_[slot].get() != buffer) ++slot;
  Job* job = jobs_[slot].get();
  job->buffer = buffer;
  job->index = index;
  job->pending = (dir_.empty() ? 0 : 1) + (ffmpeg_ ? 1 : 0);
  if (job->pending == 0) {
    free_.push_back(buffer);
    ++done_;
    cv_free_.notify_one();
    return;
  }
  if (!dir_.empty()) png_queue_.push_back(job);
  if (ffmpeg_) video_queue_.push_back(job);
  cv_work_.notify_all();
}

void FrameWriter::release(Job* job) {
  // Called with mutex_ held.
  if (--job->pending == 0) {
    free_.push_back(job->buffer);
    ++done_;
    cv_free_.notify_all();
  }
}

void FrameWriter::pngWorker() {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width_) * height_ * 3);
  const std::size_t stride = static_cast<std::size_t>(width_) * 3;
  for (;;) {
    Job* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_work_.wait(lock, [this] { return closing_ || !png_queue_.empty(); });
      if (png_queue_.empty()) return;
      job = png_queue_.front();
      png_queue_.pop_front();
    }
    // GL rows are bottom-up, PNG rows top-down (a local flip, not stb's global flag); RGB PNGs
    // encode a quarter faster than RGBA ones.
    const std::uint8_t* src = job->buffer->data();
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* in = src + static_cast<std::size_t>(width_) * 4 * (height_ - 1 - y);
      std::uint8_t* out = rgb.data() + stride * y;
      for (int x = 0; x < width_; ++x) {
        out[3 * x] = in[4 * x];
        out[3 * x + 1] = in[4 * x + 1];
        out[3 * x + 2] = in[4 * x + 2];
      }
    }
    const std::string path = framePath(dir_, job->index);
    const double t0 = threadCpuSeconds();
    // Encoded in memory, then written atomically (a killed run leaves no truncated frame).
    std::string png;
    const int ok = stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
          static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size);
        },
        &png, width_, height_, 3, rgb.data(), static_cast<int>(stride));
    std::string write_error;
    if (ok) {
      try {
        writeFileAtomic(path, png);
      } catch (const std::exception& e) {
        write_error = e.what();
      }
    }
    const double spent = threadCpuSeconds() - t0;
    std::unique_lock<std::mutex> lock(mutex_);
    png_seconds_ += spent;
    if ((!ok || !write_error.empty()) && error_.empty())
      error_ = write_error.empty() ? "cannot write " + path : write_error;
    release(job);
  }
}

void FrameWriter::videoWorker() {
  for (;;) {
    Job* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_work_.wait(lock, [this] { return closing_ || !video_queue_.empty(); });
      if (video_queue_.empty()) return;
      job = video_queue_.front();
      video_queue_.pop_front();
    }
    const std::size_t n = job->buffer->size();
    const bool ok = std::fwrite(job->buffer->data(), 1, n, ffmpeg_) == n;
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ok && error_.empty()) error_ = "ffmpeg stopped reading frames (see its message above)";
    release(job);
  }
}

double FrameWriter::pngSeconds() const {
  std::unique_lock<std::mutex> lock(mutex_);
  return png_seconds_;
}

std::int64_t FrameWriter::framesDone() const {
  std::unique_lock<std::mutex> lock(mutex_);
  return done_;
}

void FrameWriter::finish() {
  if (finished_) return;
  finished_ = true;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    closing_ = true;
  }
  cv_work_.notify_all();
  for (std::thread& t : workers_) t.join();
  if (video_thread_.joinable()) video_thread_.join();
  if (ffmpeg_) {
    std::fclose(ffmpeg_);
    ffmpeg_ = nullptr;
    int status = 0;
    ::waitpid(ffmpeg_pid_, &status, 0);
    if ((!WIFEXITED(status) || WEXITSTATUS(status) != 0) && error_.empty())
      error_ = "ffmpeg failed writing " + video_ +
               (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (could not start it)" : "");
    // ffmpeg wrote a temporary name next to the video: renamed only when complete.
    std::error_code ec;
    if (error_.empty()) {
      fs::rename(videoTempPath(video_), video_, ec);
      if (ec) error_ = "cannot write " + video_ + ": " + ec.message();
    }
    if (!error_.empty()) fs::remove(videoTempPath(video_), ec);
  }
  if (!error_.empty()) throw std::runtime_error(error_);
}

// ---------------------------------------------------------------------------------------------
// Options and session

FrameSettings parseFrameOptions(const FrameOptions& opt) {
  FrameSettings s;
  s.frames_dir = opt.frames_dir;
  s.video = opt.video;
  if (opt.frame_every < 1) throw UsageError("--frame-every expects a positive integer");
  s.frame_every = opt.frame_every;
  if (std::string e = render::parseImageSize(opt.size, s.width, s.height); !e.empty())
    throw UsageError(e);
  if (opt.view.empty() || opt.view == "fit") {
    s.view_mode = FrameSettings::ViewMode::Fit;
  } else if (opt.view == "scene") {
    s.view_mode = FrameSettings::ViewMode::Scene;
  } else {
    s.view_mode = FrameSettings::ViewMode::Explicit;
    if (std::string e = render::parseViewRect(opt.view, s.view); !e.empty()) throw UsageError(e);
  }
  if (!(opt.trails >= 0.0) || !std::isfinite(opt.trails))
    throw UsageError("--trails expects a number of seconds >= 0");
  s.trails = opt.trails;
  if (std::string e = s.overlays.parse(opt.overlay); !e.empty()) throw UsageError("--overlay: " + e);
  return s;
}

render::Camera cameraFor(const FrameSettings& settings, const World& world_at_start,
                         const Scene& scene) {
  const render::ViewRect bounds{scene.bounds_min, scene.bounds_max};
  render::ViewRect view = bounds;
  if (settings.view_mode == FrameSettings::ViewMode::Fit)
    view = render::fitAgentsAndGoals(world_at_start, bounds);
  else if (settings.view_mode == FrameSettings::ViewMode::Explicit)
    view = settings.view;
  return render::Camera::fit(view, settings.width, settings.height);
}

FrameSession::FrameSession(const FrameSettings& settings, const render::Camera& camera,
                           double fps, std::int64_t expected_frames, bool progress)
    : settings_(settings), camera_(camera), expected_(expected_frames), progress_(progress) {
  if (!settings_.video.empty() && findFfmpeg().empty()) {
    if (settings_.frames_dir.empty())
      throw std::runtime_error("--video " + settings_.video +
                               " needs ffmpeg, which is not installed (Debian: apt-get install "
                               "ffmpeg); nothing was rendered");
    std::cerr << "autorvo: ffmpeg is not installed (Debian: apt-get install ffmpeg), so no video "
              << settings_.video << " is written; PNG frames still go to " << settings_.frames_dir
              << "\n";
    settings_.video.clear();
  }
  std::string error;
  context_ = OsmesaContext::create(camera_.width, camera_.height, &error);
  if (!context_) throw std::runtime_error("cannot create an off-screen OpenGL context: " + error);
  renderer_ = std::make_unique<render::Renderer>();
  if (!renderer_->init(&error)) throw std::runtime_error("renderer set-up failed: " + error);
  style_ = std::make_unique<render::RenderStyle>();
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  writer_ = std::make_unique<FrameWriter>(camera_.width, camera_.height, settings_.frames_dir,
                                          settings_.video, fps, static_cast<int>(cores));
  start_ = last_progress_ = std::chrono::steady_clock::now();
}

FrameSession::~FrameSession() {
  writer_.reset();
  if (renderer_ && context_) {
    context_->makeCurrent();
    renderer_->shutdown();
  }
}

void FrameSession::setStyle(const render::RenderStyle& s) { *style_ = s; }

double FrameSession::pngSeconds() const { return writer_ ? writer_->pngSeconds() : 0.0; }

void FrameSession::renderFrame(const render::RenderScene& scene) {
  std::vector<std::uint8_t>* buffer = writer_->acquire();
  const auto t0 = std::chrono::steady_clock::now();
  renderer_->draw(scene, camera_, *style_);
  // glReadPixels waits for the frame; encoding then overlaps the next frame's work.
  render::Renderer::readPixelsRgba(camera_.width, camera_.height, buffer->data());
  render_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writer_->submit(buffer, rendered_++);
  if (progress_) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_progress_).count() >= 0.25) {
      last_progress_ = now;
      printProgress(false);
    }
  }
}

double FrameSession::wallSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string FrameSession::progressText() const {
  const double el = wallSeconds();
  char buf[96];
  if (expected_ > 0)
    std::snprintf(buf, sizeof buf, "frames %lld/%lld  %.1f fps", static_cast<long long>(rendered_),
                  static_cast<long long>(expected_), el > 0 ? rendered_ / el : 0.0);
  else
    std::snprintf(buf, sizeof buf, "frames %lld  %.1f fps", static_cast<long long>(rendered_),
                  el > 0 ? rendered_ / el : 0.0);
  return buf;
}

void FrameSession::printProgress(bool final_line) {
  const double el = wallSeconds();
  const double fps = el > 0 ? rendered_ / el : 0.0;
  const double eta = (expected_ > rendered_ && fps > 0) ? (expected_ - rendered_) / fps : 0.0;
  std::fprintf(stderr, "\r%s  ETA %.1f s ", progressText().c_str(), eta);
  if (final_line) std::fprintf(stderr, "\n");
}

void FrameSession::finish() {
  if (writer_) writer_->finish();
  if (progress_) printProgress(true);
}

// ---------------------------------------------------------------------------------------------
// RunFrames

struct RunFrames::Impl {
  FrameSettings settings;
  render::TrailHistory trails;
  render::RenderScene scene;
  std::unique_ptr<FrameSession> session;
  // --overlay fans,samples: a second instance of the run's method re-decides every agent with an
  // inspection on rendered frames only (AutoRVO fills it; other methods draw nothing).
  std::unique_ptr<Method> inspector;
  InspectionOverlayOptions inspection;
};

RunFrames::RunFrames(const FrameOptions& options, const World& world, const Scene& scene,
                     std::int64_t steps, bool progress)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.settings = parseFrameOptions(options);
  m.trails = render::TrailHistory(m.settings.trails);
  render::beginScene(m.scene, world.types(), world.obstacles(),
                     render::ViewRect{scene.bounds_min, scene.bounds_max});
  m.scene.caption = scene.name + " / " + scene.method;
  const double fps = 1.0 / (scene.dt * m.settings.frame_every);
  const std::int64_t expected = steps / m.settings.frame_every + 1;
  // The run prints the progress line; the session only supplies its text.
  (void)progress;
  m.session = std::make_unique<FrameSession>(m.settings, cameraFor(m.settings, world, scene), fps,
                                             expected, false);
}

RunFrames::~RunFrames() = default;

void RunFrames::onStep(const World& world, std::int64_t k, bool recorded) {
  Impl& m = *impl_;
  if (recorded && m.settings.trails > 0.0) {
    // The same samples (time and footprint centre) the CSV gets, for identical re-renders.
    for (const Agent& a : world.agents())
      m.trails.add(a.id, a.type_index, world.time(),
                   footprintCentreOf(world.types()[a.type_index], a.state));
    m.trails.prune(world.time());
  }
  if (k % m.settings.frame_every != 0) return;
  render::buildFrame(world, &m.trails, m.settings.overlays, m.scene);
  if (m.settings.overlays.fans || m.settings.overlays.samples) {
    if (!m.inspector && world.method()) {
      m.inspector = makeMethod(world.method()->name());
      m.inspection.fans = m.inspection.directions = m.settings.overlays.fans;
      m.inspection.samples = m.inspection.chosen = m.settings.overlays.samples;
      m.inspection.neighbours = false;  // --overlay links draws those
    }
    if (m.inspector) addWorldInspectionOverlays(*m.inspector, world, {}, m.inspection, m.scene);
  }
  m.session->renderFrame(m.scene);
}

void RunFrames::finish(bool quiet) {
  Impl& m = *impl_;
  m.session->finish();
  if (quiet) return;
  const double el = m.session->wallSeconds();
  const FrameSettings& used = m.session->settings();
  if (!used.frames_dir.empty())
    std::printf("  frames: %s/frame_%%06d.png (%lld frames, %dx%d, %.1f frames/s wall)\n",
                m.settings.frames_dir.c_str(), static_cast<long long>(m.session->framesRendered()),
                m.settings.width, m.settings.height, el > 0 ? m.session->framesRendered() / el : 0.0);
  if (!used.video.empty()) std::printf("  video: %s\n", used.video.c_str());
}

std::string RunFrames::progressText() const {
  return impl_ && impl_->session ? "  " + impl_->session->progressText() : "";
}

}  // namespace arvo::cli

#else  // built without the renderer: --frames and --video fail with a clear message.

namespace arvo::cli {

struct RunFrames::Impl {};

RunFrames::RunFrames(const FrameOptions&, const World&, const Scene&, std::int64_t, bool) {
  throw std::runtime_error("--frames/--video need the renderer, and this autorvo was built "
                           "without it (AUTORVO_BUILD_RENDERER=OFF)");
}
RunFrames::~RunFrames() = default;
void RunFrames::onStep(const World&, std::int64_t, bool) {}
void RunFrames::finish(bool) {}
std::string RunFrames::progressText() const { return ""; }

}  // namespace arvo::cli

#endif
