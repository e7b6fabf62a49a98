// Headless frames: PNG files (stb_image_write, encoded on worker threads while the next frame
// renders) and an optional MP4 through an ffmpeg pipe; the OSMesa session that renders them;
// and the glue `autorvo run --frames` uses.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/render/render_scene.hpp"
#include "engine/core/scene.hpp"
#include "headless/cli.hpp"

namespace arvo::render {
class Renderer;
struct RenderStyle;
}

namespace arvo::cli {

class OsmesaContext;

/// Writes frames given as RGBA8, bottom row first (GL order), as RGB PNGs. PNGs go to
/// dir/frame_%06d.png on `threads` workers; the video (if any) gets every frame in order on
/// its own thread. Buffers cycle through a small pool, so memory stays bounded.
class FrameWriter {
 public:
  /// dir "" = no PNGs; video "" = no video. Throws std::runtime_error when ffmpeg cannot be
  /// started or the folder cannot be created.
  FrameWriter(int width, int height, const std::string& dir, const std::string& video,
              double fps, int threads);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// A free buffer of width*height*4 bytes (blocks while all are in flight).
  std::vector<std::uint8_t>* acquire();
  /// Queues the buffer as frame `index` (its file name); the writer gives it back when done.
  void submit(std::vector<std::uint8_t>* buffer, std::int64_t index);
  /// Waits for every queued frame, closes the video. Throws std::runtime_error on any write error.
  void finish();
  std::int64_t framesDone() const;
  /// CPU seconds the workers spent encoding and writing PNGs (all threads summed).
  double pngSeconds() const;
  /// Path of frame `index` in `dir`.
  static std::string framePath(const std::string& dir, std::int64_t index);

 private:
  struct Job {
    std::vector<std::uint8_t>* buffer;
    std::int64_t index;
    int pending;  // consumers still using the buffer (PNG and/or video)
  };
  void pngWorker();
  void videoWorker();
  void release(Job* job);

  int width_, height_;
  std::string dir_, video_;
  std::vector<std::unique_ptr<std::vector<std::uint8_t>>> pool_;
  std::vector<std::vector<std::uint8_t>*> free_;
  std::deque<Job*> png_queue_, video_queue_;
  std::vector<std::unique_ptr<Job>> jobs_;
  mutable std::mutex mutex_;
  std::condition_variable cv_work_, cv_free_;
  bool closing_ = false;
  std::int64_t done_ = 0;
  double png_seconds_ = 0.0;
  std::string error_;
  std::FILE* ffmpeg_ = nullptr;
  int ffmpeg_pid_ = -1;
  std::vector<std::thread> workers_;
  std::thread video_thread_;
  bool finished_ = false;
};

/// Full path of ffmpeg on PATH, or "" when it is not installed.
std::string findFfmpeg();

/// Frame options after parsing and validation.
struct FrameSettings {
  std::string frames_dir;
  std::string video;
  int frame_every = 1;
  int width = 1280, height = 720;
  enum class ViewMode { Fit, Scene, Explicit } view_mode = ViewMode::Fit;
  render::ViewRect view;
  double trails = 0.0;
  render::OverlayOptions overlays;
  bool enabled() const { return !frames_dir.empty() || !video.empty(); }
};
/// Validates the command-line frame options; throws UsageError naming the bad option.
FrameSettings parseFrameOptions(const FrameOptions& opt);

/// One OSMesa context + renderer + frame writer, with a progress line on stderr.
class FrameSession {
 public:
  /// Creates the context and the writer (throws std::runtime_error with a clear reason, e.g.
  /// ffmpeg missing or no OSMesa context). expected_frames only feeds the ETA.
  FrameSession(const FrameSettings& settings, const render::Camera& camera, double fps,
               std::int64_t expected_frames, bool progress);
  ~FrameSession();
  /// Renders and queues one frame.
  void renderFrame(const render::RenderScene& scene);
  /// Flushes everything (throws on write errors) and ends the progress line.
  void finish();
  std::int64_t framesRendered() const { return rendered_; }
  /// Wall seconds spent drawing and reading pixels back; CPU seconds encoding PNGs (all workers).
  double renderSeconds() const { return render_seconds_; }
  double pngSeconds() const;
  double wallSeconds() const;
  /// "frames 12/300 9.8 fps" for progress lines.
  std::string progressText() const;
  const render::Camera& camera() const { return camera_; }
  /// The settings in effect (video cleared when ffmpeg is missing and PNGs were asked for).
  const FrameSettings& settings() const { return settings_; }
  void setStyle(const render::RenderStyle& s);

 private:
  void printProgress(bool final_line);

  FrameSettings settings_;
  render::Camera camera_;
  std::unique_ptr<OsmesaContext> context_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::RenderStyle> style_;
  std::unique_ptr<FrameWriter> writer_;
  std::int64_t rendered_ = 0, expected_ = 0;
  double render_seconds_ = 0.0;
  bool progress_ = false;
  std::chrono::steady_clock::time_point start_, last_progress_;
};

/// The camera the settings ask for, for a world at its start (stable over a whole run).
render::Camera cameraFor(const FrameSettings& settings, const World& world_at_start,
                         const Scene& scene);

/// `autorvo run --frames/--video`: keeps the trails from the recorded samples and renders every
/// frame_every-th step. Only reads the world, so the simulation is unchanged.
class RunFrames {
 public:
  /// Validates the options and opens the session; throws UsageError (bad option) or
  /// std::runtime_error (no OSMesa context, ffmpeg missing with --video only, ...).
  RunFrames(const FrameOptions& options, const World& world, const Scene& scene,
            std::int64_t steps, bool progress);
  ~RunFrames();
  RunFrames(const RunFrames&) = delete;
  RunFrames& operator=(const RunFrames&) = delete;
  /// Call after step k (k = 0 for the initial state); `recorded` = this step went to the CSV.
  void onStep(const World& world, std::int64_t k, bool recorded);
  /// Flushes frames (throws on write errors); prints where they are unless quiet.
  void finish(bool quiet);
  /// "  frames 12/300 9.8 fps" for the run's progress line.
  std::string progressText() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arvo::cli
